// The daemon's DDS side: one DomainParticipant, every afsd topic, a publisher thread and a command
// subscriber.
//
// Threading contract (docs/architecture.md sections 2 and 4: the loop never waits on DDS):
//   - push_*() are wait-free and allocation-free; each queue has ONE producer thread. The real-time
//     loop owns drive state, drive identity, setpoint, prediction, alarm, health and reply; the DEM thread owns
//     push_dem_result(). A full queue drops the sample and counts it (reported in LoopHealth).
//   - The publisher thread drains the queues. Telemetry (drive state, setpoint, prediction) is
//     decimated to telemetry_rate_hz, newest sample wins (per node for drive state); health to
//     health_rate_hz; alarms, replies and DEM results are published one for one.
//   - pop_command() (loop thread only) hands over commands exactly as received, unvalidated; the
//     daemon validates each and answers with push_reply(make_reply(...)).
//   - publish_configuration() writes at once; call it from a non-real-time thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "config/feeder_config.hpp"
#include "daemon/rt/spsc_queue.hpp"
#include "dds/samples.hpp"

namespace afsd::dds {

struct BridgeCounters {
  std::uint64_t dropped_samples = 0;  // pushes refused because a queue was full
  std::uint64_t commands_received = 0;
  std::uint64_t commands_dropped = 0;   // command queue full: answered "rejected" by the bridge
  std::uint64_t published_samples = 0;  // everything written to DDS
};

// Fills a configuration sample from the loaded config (the daemon updates gap and powder as they
// change at run time).
ConfigurationSample make_configuration_sample(const config::FeederConfig& config);

class DdsBridge {
 public:
  // Queue sizes: enough for the loop at 1 kHz between two publisher wake-ups (at most 10 ms apart).
  static constexpr std::size_t kTelemetryQueueCapacity = 64;
  static constexpr std::size_t kDriveQueueCapacity = 128;  // several drives per cycle
  static constexpr std::size_t kEventQueueCapacity = 64;   // alarms, replies, commands, DEM results

  // Cleans stale shared-memory files (if configured), creates the participant, every topic and the
  // publisher thread. Throws std::runtime_error if DDS cannot start.
  explicit DdsBridge(const config::DdsConfig& config, const std::string& participant_name = "afsd-feederd");
  // Publishes what is still queued (the last alarms of a shutdown), then stops.
  ~DdsBridge();
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  // Real-time side: wait-free, no allocation. False when the queue was full (sample dropped).
  bool push_drive_state(const DriveStateSample& sample) noexcept;
  bool push_drive_identity(const DriveIdentitySample& sample) noexcept;  // published one for one
  bool push_setpoint(const SetpointSample& sample) noexcept;
  bool push_prediction(const PredictionSample& sample) noexcept;
  bool push_alarm(const AlarmSample& sample) noexcept;
  bool push_health(const LoopHealthSample& sample) noexcept;
  bool push_reply(const CommandReplySample& sample) noexcept;
  bool push_dem_result(const DemResultSample& sample) noexcept;  // DEM thread
  bool pop_command(CommandSample& out) noexcept;

  // Non-real-time: writes the transient-local configuration now.
  void publish_configuration(const ConfigurationSample& sample);

  BridgeCounters counters() const noexcept;

 private:
  struct Impl;
  void run_publisher();
  void drain_and_publish(std::int64_t now_ns, bool flush);
  void count_drop(bool pushed) noexcept;

  config::DdsConfig config_;
  std::unique_ptr<Impl> impl_;

  rt::SpscQueue<DriveStateSample, kDriveQueueCapacity> drive_queue_;
  rt::SpscQueue<SetpointSample, kTelemetryQueueCapacity> setpoint_queue_;
  rt::SpscQueue<PredictionSample, kTelemetryQueueCapacity> prediction_queue_;
  rt::SpscQueue<LoopHealthSample, kTelemetryQueueCapacity> health_queue_;
  rt::SpscQueue<DriveIdentitySample, kEventQueueCapacity> identity_queue_;
  rt::SpscQueue<AlarmSample, kEventQueueCapacity> alarm_queue_;
  rt::SpscQueue<CommandReplySample, kEventQueueCapacity> reply_queue_;
  rt::SpscQueue<DemResultSample, kEventQueueCapacity> dem_queue_;
  rt::SpscQueue<CommandSample, kEventQueueCapacity> command_queue_;

  std::atomic<std::uint64_t> dropped_samples_{0};
  std::atomic<std::uint64_t> commands_received_{0};
  std::atomic<std::uint64_t> commands_dropped_{0};
  std::atomic<std::uint64_t> published_samples_{0};

  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;
  bool stop_ = false;
  std::thread publisher_;
};

}  // namespace afsd::dds
