// What afsd-web knows of the rig: the newest sample of each topic (as afsd-monitor --json writes
// it: tools/monitor_json.hpp), the active alarms, the DEM results, counts for /metrics, and every
// sample as an event for the /api/events streams. Fed from the DDS listener threads, read by the
// HTTP threads; one mutex.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

namespace afsd::web {

// Counts of the alarms raised (active samples) seen by this afsd-web, by code and severity.
struct AlarmCount {
  std::uint32_t code = 0;
  std::string severity;
  std::uint64_t raised = 0;
};

// A copy of what /api/state, /api/alarms and /metrics report, taken under the lock.
struct RigSnapshot {
  nlohmann::json state;   // /api/state
  nlohmann::json alarms;  // /api/alarms
  nlohmann::json dem;     // /api/dem: the DEM results kept, oldest first
  std::map<std::uint32_t, std::size_t> active_by_code;
  std::map<std::pair<std::uint32_t, std::string>, std::uint64_t> raised_by_code;
  std::uint64_t dem_points = 0;
  std::uint64_t dem_points_jammed = 0;
  std::uint64_t samples = 0;
};

class RigState {
 public:
  static constexpr std::size_t kEventsKept = 4096;  // a stream that falls further behind skips ahead
  static constexpr std::size_t kDemResultsKept = 200;
  static constexpr std::size_t kRecentAlarmsKept = 50;
  // The graphs' history: one point per kHistoryStepNs of the setpoints' time, kHistoryPointsKept of
  // them (5 minutes), so a page opened late or reloaded starts with the last minutes.
  static constexpr std::uint64_t kHistoryStepNs = 250'000'000;
  static constexpr std::size_t kHistoryPointsKept = 1200;

  // One sample of `topic` ("setpoint", "drive_state", "alarm", ...: afsd-monitor --json's names).
  void add(const std::string& topic, nlohmann::json sample);

  RigSnapshot snapshot() const;
  // /api/history: the graphs' points, oldest first.
  nlohmann::json history() const;

  // The sequence number the next event will get: where a new stream starts.
  std::uint64_t next_event() const;
  // The events from `cursor` on as Server-Sent Events text ("data: {...}\n\n" each), waiting up to
  // `timeout` for one; "" when none came or stop() was called. Advances the cursor.
  std::string events_from(std::uint64_t& cursor, std::chrono::milliseconds timeout);
  // Wakes every waiting stream for good (shutdown).
  void stop();
  bool stopped() const;

 private:
  void keep_history(const nlohmann::json& setpoint);  // under the lock

  mutable std::mutex mutex_;
  std::condition_variable event_added_;
  bool stopped_ = false;

  std::map<std::string, nlohmann::json> latest_;    // setpoint, prediction, loop_health, ...
  std::map<std::uint64_t, nlohmann::json> drives_;  // by node ID
  std::optional<std::chrono::steady_clock::time_point> last_setpoint_;
  // The active alarms by (code, source): a sample with active false clears its pair.
  std::map<std::pair<std::uint32_t, std::string>, nlohmann::json> active_;
  std::deque<nlohmann::json> recent_alarms_;
  std::map<std::pair<std::uint32_t, std::string>, std::uint64_t> raised_;
  std::deque<nlohmann::json> dem_results_;
  std::deque<nlohmann::json> history_;
  std::uint64_t dem_points_ = 0;
  std::uint64_t dem_points_jammed_ = 0;
  std::uint64_t samples_ = 0;

  std::deque<std::string> events_;  // events_[i] has sequence number first_event_ + i
  std::uint64_t first_event_ = 0;
};

}  // namespace afsd::web
