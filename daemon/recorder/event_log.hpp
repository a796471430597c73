// The event log (docs/recorder.md): every alarm, every command (accepted or rejected, why, and who
// sent it), the result of every SDO transfer an operator asked for, every lifecycle change, every calibration and
// parameter set, and the daemon's own start and stop, as JSON lines appended to <state_dir>/events.jsonl.
//
// Threading: push() is the loop's (one producer, wait-free, no allocation; a full queue drops the
// event and counts it, and the count goes into the log). append() is for the other threads (main,
// recorder), under a mutex. A writer thread of its own takes both every fsync interval, writes them
// in time order with one write() and fdatasync()s the file: a SIGKILL or a power loss loses at most
// the events of the last interval. The file is rotated by size: events.jsonl -> events.1.jsonl ->
// ... -> events.<files>.jsonl, the oldest deleted.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/rt/spsc_queue.hpp"
#include "dds/samples.hpp"

namespace afsd::recorder {

struct AlarmEvent {
  dds::AlarmSample alarm;
};
struct CommandEvent {
  dds::CommandSample command;
  bool accepted = false;
  dds::FixedText<48> field;    // the rejected field
  dds::FixedText<192> reason;  // why it was rejected
};
// The end of an operator's SDO transfer (docs/architecture.md section 6.3): the command it answers
// (with its sender) and the result.
struct SdoEvent {
  dds::CommandSample command;
  bool done = false;             // false: aborted or lost
  std::uint32_t abort_code = 0;  // CiA 301
  dds::FixedText<96> abort_text;
  std::int64_t value = 0;  // a read's value, as the command's type reads it
  std::uint32_t size = 0;  // a read's bytes
};
// The names point at static text (the loop's to_string()).
struct LifecycleEvent {
  const char* from = "";
  const char* to = "";
  dds::FixedText<160> reason;
};
struct CalibrationEvent {
  std::uint32_t version = 0;
  dds::FixedText<32> powder_name;
  double phi_gap = 0.0;
  double phi_screw_eta = 0.0;
  std::uint32_t model_version = 0;
};
struct ParametersEvent {
  std::uint32_t version = 0;
  dds::FixedText<32> powder_name;
  double gap_mm = 0.0;
  std::uint32_t model_version = 0;
};

// One event of the loop, stamped there (CLOCK_REALTIME).
struct LoopEvent {
  std::int64_t time_unix_ns = 0;
  std::variant<AlarmEvent, CommandEvent, LifecycleEvent, CalibrationEvent, ParametersEvent, SdoEvent> what;
};

struct EventLogSettings {
  std::filesystem::path state_dir;
  std::int64_t fsync_interval_ms = 100;
  std::uint64_t rotate_bytes = 16ull << 20;
  std::size_t rotated_files = 5;
};

// What the log says about the run before this one.
struct PreviousRun {
  bool found = false;                       // there was a log with at least one event
  bool clean = false;                       // its last event is the daemon's "stopped"
  std::vector<nlohmann::json> last_events;  // oldest first, at most the number asked for
};

// The log files in `state_dir`, oldest first (events.<n>.jsonl ... events.1.jsonl, events.jsonl).
std::vector<std::filesystem::path> event_log_files(const std::filesystem::path& state_dir);
// Every event in them at or after `since_unix_ns`, oldest first. A line that is not JSON (a torn
// last line after a power loss) is skipped and counted in `skipped_lines` when given.
std::vector<nlohmann::json> read_events(const std::filesystem::path& state_dir, std::int64_t since_unix_ns,
                                        std::size_t* skipped_lines = nullptr);
// The last `count` events of the log and whether the run that wrote them stopped cleanly.
PreviousRun read_previous_run(const std::filesystem::path& state_dir, std::size_t count);

class EventLog {
 public:
  static constexpr std::size_t kQueueCapacity = 256;

  // Setup: creates state_dir, opens events.jsonl for appending (throws std::runtime_error when it
  // cannot), starts the writer thread.
  explicit EventLog(EventLogSettings settings);
  // Writes what is queued, then stops the writer. The daemon appends its "stopped" event before.
  ~EventLog();
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  // Loop thread only: wait-free; false when the queue was full (the event is counted as dropped).
  bool push(const LoopEvent& event) noexcept;
  // Other threads: an event of `kind` with these fields; time and sequence are added.
  void append(const std::string& kind, nlohmann::json fields);

  // Events written to the file and fsync'ed so far (tests wait for it).
  std::uint64_t events_synced() const noexcept { return synced_.load(std::memory_order_acquire); }
  std::uint64_t events_dropped() const noexcept { return dropped_.load(std::memory_order_acquire); }
  std::filesystem::path path() const { return settings_.state_dir / "events.jsonl"; }

 private:
  void run();
  void write_batch();
  void rotate();
  void open_file();

  EventLogSettings settings_;
  rt::SpscQueue<LoopEvent, kQueueCapacity> queue_;
  std::mutex mutex_;  // guards appended_, stop_
  std::condition_variable wake_;
  std::vector<nlohmann::json> appended_;
  bool stop_ = false;
  int fd_ = -1;
  std::uint64_t file_bytes_ = 0;
  std::uint64_t sequence_ = 0;
  std::uint64_t dropped_reported_ = 0;
  std::atomic<std::uint64_t> synced_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::thread writer_;
};

}  // namespace afsd::recorder
