// The real-time loop of afsd-feederd (docs/architecture.md section 3): every period, read (CAN frames, operator
// commands, new parameters), update (estimate U and omega, the model's prediction, faults, the jam
// supervisor, the control policy), write (drive targets on the next SYNC, telemetry to DDS). Each
// phase is timed; wake-up latency and overruns are measured against the absolute schedule.
//
// Lifecycle, as the loop reports it:
//   booting   -> the master boots both drives (NMT, PDO configuration by SDO, NMT start)
//   enabling  -> CiA 402 walk to Operation Enabled in profile velocity mode
//   running   -> in control; feeding when the operator has enabled it
//   safe_stop -> after a lost heartbeat, bus-off, a drive fault or a drive that left NMT operational
//                (it stopped by itself, e.g. after missing the master's heartbeat): screw to zero
//                first, then the traverse, then the drives disabled; an operator's enable restarts
//                them once the cause is gone, booting again a drive that left operational
//   stopping  -> SIGTERM/SIGINT: omega to zero, then U, then the drives disabled
//   stopped   -> the loop has returned
//   failed    -> boot or enable did not succeed; the loop has returned (the daemon exits non-zero)
//
// The loop never allocates, never blocks, never logs: it talks to other threads through wait-free
// queues (DDS bridge, log events), a triple buffer (parameters in) and a seqlock (status out).
#pragma once

#include <atomic>
#include <cstdint>

#include "daemon/alarm_codes.hpp"
#include "daemon/commands.hpp"
#include "daemon/control/control_policy.hpp"
#include "daemon/control/jam_supervisor.hpp"
#include "daemon/dds/dds_bridge.hpp"
#include "daemon/loop_parameters.hpp"
#include "daemon/rt/latency_stats.hpp"
#include "daemon/rt/seqlock.hpp"
#include "daemon/rt/spsc_queue.hpp"
#include "daemon/rt/triple_buffer.hpp"
#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/canopen/master.hpp"

namespace afsd::daemon {

enum class Lifecycle : std::uint8_t { kBooting, kEnabling, kRunning, kSafeStop, kStopping, kStopped, kFailed };
const char* to_string(Lifecycle lifecycle);

// What the main thread sees of the loop (systemd STATUS=, stop sequencing, tests).
struct LoopStatus {
  Lifecycle lifecycle = Lifecycle::kBooting;
  bool enabled = false;
  double omega_cmd_rpm = 0.0;
  double omega_rpm = 0.0;
  double u_cmd_mm_s = 0.0;
  double u_mm_s = 0.0;
  double rf = 0.0;
  double rf_crit = 0.0;
  double margin = 0.0;
  double gap_mm = 0.0;
  dds::FixedText<32> powder_name;
  control::ClampReason clamp_reason = control::ClampReason::kDisabled;
  control::JamPhase jam_phase = control::JamPhase::kMonitoring;
  int jam_tries = 0;
  std::uint64_t jams = 0;
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  double wake_latency_p99_us = 0.0;
  double wake_latency_max_us = 0.0;
  double deposited_g = 0.0;  // the twin's powder deposited over the run
  can::BusState bus_state = can::BusState::kErrorActive;
  std::uint32_t parameters_version = 0;
  std::uint32_t model_version = 0;  // as on the prediction topic
  dds::FixedText<160> failure;      // why the loop failed or safe-stopped
};

// A line for the daemon's log, written by the main thread (the loop never logs itself).
struct LogEvent {
  enum class Level : std::uint8_t { kInfo, kWarning, kError } level = Level::kInfo;
  dds::FixedText<224> text;
};

struct LoopOptions {
  double loop_rate_hz = 500.0;
  int rt_priority = 80;
  bool simulated_bus = false;      // reported as bus state "simulated"
  double enable_timeout_s = 10.0;  // boot done to Operation Enabled
  double stop_timeout_s = 10.0;    // SIGTERM to drives disabled, at most
};

class FeederLoop;

// An ASD-A2 drive whose bus events go to the loop. Handlers run inside Master::poll() on the loop
// thread.
class LoopDrive final : public asda_a2::AsdaA2Drive {
 public:
  LoopDrive(FeederLoop& loop, dds::DriveRole role, canopen::NodeId node, const asda_a2::Profile& profile)
      : AsdaA2Drive(node, profile), loop_(loop), role_(role) {}

  dds::DriveRole role() const { return role_; }
  bool boot_done() const { return boot_done_; }
  bool boot_ok() const { return boot_ok_; }
  bool heartbeat_ok() const { return !heartbeat_lost_; }
  // Booted and reporting NMT operational: its PDOs (feedback, targets) flow.
  bool operational() const { return operational_; }
  bool in_contact() const { return heartbeat_ok() && operational(); }
  void reboot_started() { boot_done_ = boot_ok_ = false; }
  // The jam signature: an overload EMCY since the last fault reset, or AL006/AL023 in 0x603F.
  bool overloaded() const { return overload_emcy_ || (alarm() != nullptr && alarm()->jam_signature); }
  void clear_overload_emcy() { overload_emcy_ = false; }

  void on_boot(const canopen::BootResult& result) override;
  void on_nmt_state(canopen::NmtState state) override;
  void on_heartbeat_lost(canopen::TimePoint last_seen, canopen::TimePoint now) override;
  void on_heartbeat_regained(canopen::TimePoint now) override;
  void on_emcy(const canopen::Emcy& emcy, canopen::TimePoint now) override;
  void on_bus_state(can::BusState previous, can::BusState current) override;

 protected:
  void on_state_change(ds402::State previous, ds402::State current, canopen::TimePoint now) override;
  void on_error_code(std::uint16_t previous, std::uint16_t current, canopen::TimePoint now) override;

 private:
  FeederLoop& loop_;
  dds::DriveRole role_;
  bool boot_done_ = false;
  bool boot_ok_ = false;
  bool heartbeat_lost_ = false;
  bool operational_ = false;
  bool overload_emcy_ = false;
};

class FeederLoop {
 public:
  // Registers both drives with the master (setup time). The bridge must outlive the loop.
  FeederLoop(canopen::Master& master, dds::DdsBridge& bridge, const asda_a2::Profile& screw_profile,
             canopen::NodeId screw_node, const asda_a2::Profile& traverse_profile, canopen::NodeId traverse_node,
             const LoopParameters& initial, const LoopOptions& options);

  // The thread body: real-time set-up, then cycles until stopped or failed. `stop_requested` is set
  // by the main thread on SIGTERM/SIGINT.
  void run(const std::atomic<bool>& stop_requested);

  // One cycle at `now_ns` (CLOCK_MONOTONIC, the clock of canopen::Clock too). Its dt is the time
  // measured since the previous cycle, so the jam timers, the ramp limit and the deposited mass count
  // the periods the cycle timer skipped after an overrun. run() calls it after every wake-up; a test
  // may call it on a clock of its own (after booting the master itself).
  void step(std::int64_t now_ns);

  // Other threads: new parameters in (one writer: the main thread), status and log lines out.
  rt::TripleBuffer<LoopParameters>& parameters_input() { return parameters_input_; }
  // The DEM thread's hand-offs (one writer each: the DEM thread): refitted coefficients, and alarms
  // the loop numbers and publishes with its own (alarm_id, acknowledge). A full alarm queue drops.
  rt::TripleBuffer<ModelCalibration>& calibration_input() { return calibration_input_; }
  bool push_alarm(const dds::AlarmSample& alarm) { return alarm_input_.try_push(alarm); }
  LoopStatus status() const { return status_.load(); }
  const std::atomic<std::uint64_t>& heartbeat() const { return heartbeat_; }
  bool pop_log(LogEvent& event) { return log_queue_.try_pop(event); }
  // Set once the drives are enabled and the loop runs (systemd READY=1).
  bool ready() const { return ready_.load(std::memory_order_acquire); }

  // Bus events from the drives (loop thread, inside poll()).
  void drive_booted(LoopDrive& drive, const canopen::BootResult& result);
  void drive_heartbeat(LoopDrive& drive, bool lost, double silent_ms);
  void drive_left_operational(LoopDrive& drive, canopen::NmtState state);
  void drive_emcy(LoopDrive& drive, const canopen::Emcy& emcy);
  void drive_state_changed(LoopDrive& drive, ds402::State previous, ds402::State current);
  void drive_error_code(LoopDrive& drive, std::uint16_t current);
  void bus_state_changed(can::BusState previous, can::BusState current);

 private:
  void cycle(std::int64_t now_ns, canopen::TimePoint now, double dt_s);
  void read(canopen::TimePoint now);
  void update(double dt_s);
  void write(canopen::TimePoint now);

  void handle_command(const dds::CommandSample& command, canopen::TimePoint now);
  void take_parameters(const LoopParameters& next);
  void take_calibration(const ModelCalibration& next);
  void apply_calibration();
  void advance_lifecycle();
  void enter_safe_stop(const char* why);
  // Disables both drives once both axes stand (or the stop timeout passed); true when it did now.
  bool disable_drives_once_stopped(bool stopped);
  bool fault_present() const;
  void publish_telemetry();
  void publish_health();
  void publish_status();
  void raise(dds::AlarmSeverity severity, std::uint32_t code, const char* source, const char* field, const char* format,
             ...) __attribute__((format(printf, 6, 7)));
  void emit_alarm(dds::AlarmSample& alarm);  // numbers, publishes, tracks and logs one alarm
  void clear_alarm(std::uint32_t code, const char* source);
  void log(LogEvent::Level level, const char* format, ...) __attribute__((format(printf, 3, 4)));

  canopen::Master& master_;
  dds::DdsBridge& bridge_;
  LoopOptions options_;
  LoopDrive screw_;
  LoopDrive traverse_;

  LoopParameters parameters_;
  ModelCalibration calibration_;     // the newest from the DEM thread; version 0: none yet
  std::uint32_t model_version_ = 0;  // +1 for every coefficient set taken (reload or calibration)
  feeder::FeederModel model_;
  OperatorSettings settings_;
  control::ControlPolicy policy_;
  control::JamSupervisor jam_;
  control::Setpoint setpoint_;
  control::JamOutputs jam_out_;
  feeder::Evaluation prediction_;
  control::PlantState plant_;
  double screw_torque_percent_ = 0.0;

  Lifecycle lifecycle_ = Lifecycle::kBooting;
  double lifecycle_time_s_ = 0.0;
  bool drives_disabled_ = false;
  can::BusState bus_state_ = can::BusState::kErrorActive;
  dds::FixedText<160> failure_;
  std::uint64_t jams_ = 0;

  // Digital twin: powder deposited over the run.
  double deposited_g_ = 0.0;
  double travel_mm_ = 0.0;

  // Timing.
  std::int64_t period_ns_;
  std::int64_t last_cycle_ns_ = 0;  // 0: no cycle yet (the first counts one period)
  rt::LatencyHistogram wake_latency_;
  rt::LatencyHistogram read_time_;
  rt::LatencyHistogram update_time_;
  rt::LatencyHistogram write_time_;
  std::uint64_t cycles_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t health_every_cycles_ = 250;
  bool fifo_ = false;
  bool memory_locked_ = false;

  // Active alarms, for acknowledge (fixed capacity: the oldest is forgotten when full).
  struct ActiveAlarm {
    std::uint32_t code = 0;
    dds::FixedText<32> source;
  };
  std::array<ActiveAlarm, 32> active_alarms_{};
  std::uint64_t next_alarm_id_ = 1;

  rt::TripleBuffer<LoopParameters> parameters_input_;
  rt::TripleBuffer<ModelCalibration> calibration_input_;
  rt::SpscQueue<dds::AlarmSample, 16> alarm_input_;
  rt::Seqlock<LoopStatus> status_;
  std::atomic<std::uint64_t> heartbeat_{0};
  std::atomic<bool> ready_{false};
  rt::SpscQueue<LogEvent, 256> log_queue_;
};

}  // namespace afsd::daemon
