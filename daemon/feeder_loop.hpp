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
// Commissioning (daemon/loop_commissioning.cpp, docs/architecture.md section 6.3): SDO reads and
// writes an operator sends over DDS go to the master, which runs them asynchronously; the reply waits
// for the result. Writes and NMT resets only while the feeder is disabled and both axes stand.
//
// The loop never allocates, never blocks, never logs: it talks to other threads through wait-free
// queues (DDS bridge, log events, the event log), a triple buffer (parameters in), a seqlock (status
// out) and the flight recorder's overwrite rings (daemon/recorder, docs/recorder.md).
#pragma once

#include <atomic>
#include <cstdint>

#include "daemon/alarm_book.hpp"
#include "daemon/alarm_codes.hpp"
#include "daemon/commands.hpp"
#include "daemon/commissioning.hpp"
#include "daemon/control/control_policy.hpp"
#include "daemon/control/jam_supervisor.hpp"
#include "daemon/dds/dds_bridge.hpp"
#include "daemon/loop_drive.hpp"
#include "daemon/loop_log.hpp"
#include "daemon/loop_parameters.hpp"
#include "daemon/recorder/event_log.hpp"
#include "daemon/recorder/flight_recorder.hpp"
#include "daemon/recorder/time_text.hpp"
#include "daemon/rt/latency_stats.hpp"
#include "daemon/rt/seqlock.hpp"
#include "daemon/rt/spsc_queue.hpp"
#include "daemon/rt/triple_buffer.hpp"
#include "daemon/telemetry.hpp"
#include "drivers/canopen/master.hpp"

namespace afsd::daemon {

// The loop's lifecycle (docs/architecture.md section 3.1; moved by loop_lifecycle.cpp, one enter() each).
enum class Lifecycle : std::uint8_t {
  kBooting,   // the master boots both drives (identity, PDO mapping, NMT start); nothing moves
  kEnabling,  // both booted: CiA 402 brought to Operation Enabled, within LoopOptions::enable_timeout_s
  kRunning,   // both enabled: the policy commands ω and U; the only state that takes set/enable commands as feeding
  kSafeStop,  // a fault: the screw brought to rest, then the traverse, then both disabled; an enable leaves it
  kStopping,  // SIGTERM: the same sequence as safe stop, then stopped
  kStopped,   // the drives disabled after a stop; the loop ends
  kFailed,    // boot or first enable failed: nothing was enabled; the loop ends
};
const char* to_string(Lifecycle lifecycle);
// The same state as afsd/setpoint carries it (idl/common.idl lists the states in this order).
dds::Lifecycle wire_lifecycle(Lifecycle lifecycle) noexcept;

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
  std::uint64_t alarms = 0;  // warnings and worse raised this run (SIGTERM after one is recorded)
  BusJunk bus_junk;          // dropped by the drives' intake since start
  can::BusState bus_state = can::BusState::kErrorActive;
  std::uint32_t parameters_version = 0;
  std::uint32_t model_version = 0;  // as on the prediction topic
  dds::FixedText<160> failure;      // why the loop failed or safe-stopped
};

// What the main thread learns of the CAN interface outside the loop.
struct LinkReport {
  can::ErrorCounters counters;         // rtnetlink's IFLA_CAN_BERR_COUNTER; unknown on vcan
  std::uint64_t bus_off_restarts = 0;  // the daemon's restarts of the interface (can.bus_off_restart_ms)
};

struct LoopOptions {
  double loop_rate_hz = 500.0;
  int rt_priority = 80;
  bool simulated_bus = false;          // reported as bus state "simulated"
  double enable_timeout_s = 10.0;      // boot done to Operation Enabled
  double stop_timeout_s = 10.0;        // SIGTERM to drives disabled, at most
  long implausible_in_a_row_max = 10;  // plausibility.implausible_in_a_row_max: bus-integrity safe stop
};

class FeederLoop {
 public:
  // Registers both drives with the master (setup time). The bridge must outlive the loop.
  FeederLoop(canopen::Master& master, dds::DdsBridge& bridge, const asda_a2::Profile& screw_profile,
             canopen::NodeId screw_node, const asda_a2::Profile& traverse_profile, canopen::NodeId traverse_node,
             const LoopParameters& initial, const LoopOptions& options);

  // Setup, before run(): the flight recorder gets the master's frames and one sample per cycle and
  // is asked for a recording on a jam, a drive fault, a safe stop and `afsd-cmd dump`; the event log
  // gets every alarm, command, lifecycle change, calibration and parameter set. Either may be null;
  // both must outlive the loop.
  void attach_recorders(recorder::FlightRecorder* flight, recorder::EventLog* events);
  // Setup: an alarm the loop raises in its first cycle (the previous run's end, from the event log).
  void raise_at_start(dds::AlarmSeverity severity, std::uint32_t code, std::string_view message);

  // The thread body: real-time set-up, then cycles until stopped or failed. `stop_requested` is set
  // by the main thread on SIGTERM/SIGINT.
  void run(const std::atomic<bool>& stop_requested);

  // One cycle at `now_ns` (CLOCK_MONOTONIC, the clock of canopen::Clock too). Its dt is the time
  // measured since the previous cycle, so the jam timers, the ramp limit and the deposited mass count
  // the periods the cycle timer skipped after an overrun. run() calls it after every wake-up; a test
  // may call it on a clock of its own (after booting the master itself). Returns the time the
  // cycle's write phase ended (CLOCK_MONOTONIC, ns), for the cycle timer's overrun count. The
  // clock is read once per phase (a system call each in a User-Mode Linux guest, docs/hil.md).
  std::int64_t step(std::int64_t now_ns) noexcept;

  // Other threads: new parameters in (one writer: the main thread), status and log lines out.
  rt::TripleBuffer<LoopParameters>& parameters_input() { return parameters_input_; }
  // The DEM thread's hand-offs (one writer each: the DEM thread): refitted coefficients, and alarms
  // the loop numbers and publishes with its own (alarm_id, acknowledge). A full alarm queue drops.
  rt::TripleBuffer<ModelCalibration>& calibration_input() { return calibration_input_; }
  bool push_alarm(const dds::AlarmSample& alarm) { return alarm_input_.try_push(alarm); }
  // The main thread's: alarms (a bus-off restart, daemon/afsd_feederd.cpp), and what rtnetlink says
  // of the interface (afsd/loop_health). One writer each: the main thread.
  bool push_main_alarm(const dds::AlarmSample& alarm) { return main_alarm_input_.try_push(alarm); }
  rt::TripleBuffer<LinkReport>& link_input() { return link_input_; }
  LoopStatus status() const { return status_.load(); }
  const std::atomic<std::uint64_t>& heartbeat() const { return heartbeat_; }
  bool pop_log(LogEvent& event) { return log_.pop(event); }
  // Set once the drives are enabled and the loop runs (systemd READY=1).
  bool ready() const { return ready_.load(std::memory_order_acquire); }

  // Bus events from the drives (loop thread, inside poll(); daemon/loop_drive.cpp).
  void drive_booted(LoopDrive& drive, const canopen::BootResult& result) noexcept;
  void drive_heartbeat(LoopDrive& drive, bool lost, double silent_ms) noexcept;
  void drive_left_operational(LoopDrive& drive, canopen::NmtState state) noexcept;
  void drive_emcy(LoopDrive& drive, const canopen::Emcy& emcy) noexcept;
  void drive_state_changed(LoopDrive& drive, ds402::State previous, ds402::State current) noexcept;
  void drive_error_code(LoopDrive& drive, std::uint16_t current) noexcept;
  void bus_state_changed(can::BusState previous, can::BusState current) noexcept;
  void drive_sdo_result(LoopDrive& drive, const canopen::SdoResult& result) noexcept;

 private:
  // The loop hooks: noexcept, like the bus-event handlers; nothing they call throws.
  std::int64_t cycle(std::int64_t now_ns, canopen::TimePoint now, double dt_s) noexcept;
  void read(canopen::TimePoint now) noexcept;
  void update(double dt_s) noexcept;
  void write(canopen::TimePoint now) noexcept;

  void handle_command(const dds::CommandSample& command, canopen::TimePoint now);
  // Commissioning (daemon/loop_commissioning.cpp). start_sdo() hands an accepted SDO command to the
  // master; when it cannot, it turns `outcome` into a rejection.
  void start_sdo(const dds::CommandSample& command, CommandOutcome& outcome, canopen::TimePoint now) noexcept;
  // Ends the operator's transfers the master will not answer: past their deadline, or of `node`
  // (booted again: the master dropped them); node 0: only the expired ones.
  void end_lost_sdos(canopen::TimePoint now, std::uint16_t node, const char* why) noexcept;
  void finish_sdo(const PendingSdo& sdo, const dds::CommandReplySample& reply) noexcept;
  void reset_node(canopen::NodeId node, canopen::TimePoint now) noexcept;
  // The master boots `drive` again (NMT `reset`, then the boot script); its operator transfers end,
  // since the master drops them. kBooting enables it once booted.
  void boot_again(LoopDrive& drive, canopen::TimePoint now, canopen::NmtCommand reset) noexcept;
  bool axes_standing() const noexcept;
  void publish_identity(const LoopDrive& drive, const canopen::NodeIdentity& identity) noexcept;
  void take_parameters(const LoopParameters& next);
  void take_calibration(const ModelCalibration& next);
  void apply_calibration();
  void advance_lifecycle();
  // The one place the lifecycle changes; a change restarts lifecycle_time_s_, re-entering the
  // state it is in changes nothing.
  void enter(Lifecycle next, const char* why = "");
  void enter_safe_stop(const char* why);
  // Disables both drives once both axes stand (or the stop timeout passed); true when it did now.
  bool disable_drives_once_stopped(bool stopped);
  bool fault_present() const;
  // One drive sent implausible_in_a_row_max implausible samples in a row: nothing it reports can be
  // believed (nullptr: neither).
  const LoopDrive* bus_integrity_lost() const;
  BusJunk bus_junk() const;
  // Reports junk once per burst: a warning at the first dropped frame, cleared after a quiet spell.
  void watch_bus_junk(double dt_s);
  // A heartbeat missing, the bus unusable or a drive whose samples cannot be believed: what an
  // enable cannot cure (a drive fault it can: the enable resets it).
  bool link_fault_present() const;
  void publish_telemetry();
  void publish_health();
  void publish_status();
  void record_sample() noexcept;
  void log_event(const auto& what) noexcept {
    if (events_ != nullptr) events_->push(recorder::LoopEvent{recorder::realtime_ns(), what});
  }
  void request_recording(recorder::DumpCause cause) noexcept {
    if (flight_ != nullptr) flight_->request_dump(cause);
  }

  canopen::Master& master_;
  dds::DdsBridge& bridge_;
  LoopOptions options_;
  LoopLog log_;
  AlarmBook alarms_;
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

  DepositedPowder powder_;  // the digital twin's
  BusJunk junk_seen_;       // as last reported
  bool junk_warning_active_ = false;
  double junk_quiet_s_ = 0.0;  // since the last junk

  LoopTiming timing_;
  std::int64_t last_cycle_ns_ = 0;  // 0: no cycle yet (the first counts one period)
  std::int64_t cycle_unix_ns_ = 0;  // CLOCK_REALTIME at the start of this cycle
  std::uint64_t health_every_cycles_ = 250;

  rt::TripleBuffer<LoopParameters> parameters_input_;
  rt::TripleBuffer<ModelCalibration> calibration_input_;
  rt::SpscQueue<dds::AlarmSample, 16> alarm_input_;
  rt::SpscQueue<dds::AlarmSample, 8> main_alarm_input_;
  rt::TripleBuffer<LinkReport> link_input_;
  LinkReport link_;
  PendingSdos sdos_;
  rt::Seqlock<LoopStatus> status_;
  std::atomic<std::uint64_t> heartbeat_{0};
  std::atomic<bool> ready_{false};

  recorder::FlightRecorder* flight_ = nullptr;
  recorder::EventLog* events_ = nullptr;
  dds::AlarmSample start_alarm_;  // raised in the first cycle when it has a code
};

}  // namespace afsd::daemon
