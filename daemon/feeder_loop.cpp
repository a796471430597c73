#include "daemon/feeder_loop.hpp"

#include <pthread.h>

#include <cmath>

#include "daemon/rt/cycle_timer.hpp"
#include "daemon/rt/realtime_setup.hpp"

namespace afsd::daemon {

namespace {

// The drives may be enabled: a stop request must bring them down (otherwise the loop just ends).
bool drives_may_be_enabled(Lifecycle l) {
  return l == Lifecycle::kRunning || l == Lifecycle::kSafeStop || l == Lifecycle::kEnabling;
}

// The control policy sets the targets (in safe stop and stopping, to bring the axes to rest).
bool policy_in_control(Lifecycle l) {
  return l == Lifecycle::kRunning || l == Lifecycle::kStopping || l == Lifecycle::kSafeStop;
}

}  // namespace

// ---- set-up -------------------------------------------------------------------------------------

FeederLoop::FeederLoop(canopen::Master& master, dds::DdsBridge& bridge, const asda_a2::Profile& screw_profile,
                       canopen::NodeId screw_node, const asda_a2::Profile& traverse_profile,
                       canopen::NodeId traverse_node, const LoopParameters& initial, const LoopOptions& options)
    : master_(master),
      bridge_(bridge),
      options_(options),
      alarms_(bridge, log_),
      screw_(*this, dds::DriveRole::kScrew, screw_node, screw_profile),
      traverse_(*this, dds::DriveRole::kTraverse, traverse_node, traverse_profile),
      parameters_(initial),
      model_version_(initial.version),
      model_(initial.model()),
      policy_(initial.limits),
      jam_(initial.jam),
      parameters_input_(initial) {
  timing_.period_ns = static_cast<std::int64_t>(1e9 / options.loop_rate_hz);
  timing_.rt_priority = options.rt_priority;
  settings_.gap_mm = initial.gap_mm;
  settings_.powder_index = initial.powder_index;
  health_every_cycles_ =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(options.loop_rate_hz / initial.health_rate_hz));
  master_.add_driver(screw_);
  master_.add_driver(traverse_);
  publish_status();
}

void FeederLoop::attach_recorders(recorder::FlightRecorder* flight, recorder::EventLog* events) {
  flight_ = flight;
  events_ = events;
  alarms_.record_to(events);
  if (flight != nullptr) master_.add_frame_observer(*flight);
}

void FeederLoop::raise_at_start(dds::AlarmSeverity severity, std::uint32_t code, std::string_view message) {
  start_alarm_.severity = severity;
  start_alarm_.code = code;
  start_alarm_.source.set("daemon");
  start_alarm_.message.set(message);
}

// ---- the loop -------------------------------------------------------------------------------

void FeederLoop::run(const std::atomic<bool>& stop_requested) {
  pthread_setname_np(pthread_self(), "afsd-loop");  // for top -H and /proc/PID/task
  std::string warning;
  timing_.fifo = rt::make_thread_fifo(options_.rt_priority, warning);
  if (!timing_.fifo) log_.line(LogEvent::Level::kWarning, "%s", warning.c_str());
  timing_.memory_locked = rt::lock_memory(warning);
  if (!timing_.memory_locked) log_.line(LogEvent::Level::kWarning, "%s", warning.c_str());
  rt::prefault_stack();

  rt::CycleTimer timer(timing_.period_ns);
  timer.start(rt::monotonic_ns());
  master_.boot(canopen::Clock::now());
  bool stop_seen = false;

  while (lifecycle_ != Lifecycle::kStopped && lifecycle_ != Lifecycle::kFailed) {
    const std::int64_t woke_ns = timer.wait();
    timing_.wake_latency.record(woke_ns - timer.scheduled_ns());
    if (stop_requested.load(std::memory_order_relaxed) && !stop_seen) {
      stop_seen = true;
      enter(drives_may_be_enabled(lifecycle_) ? Lifecycle::kStopping : Lifecycle::kStopped);
      settings_.request.enabled = false;
      log_.line(LogEvent::Level::kInfo, "stop requested: omega to zero, then U, then the drives disabled");
    }
    timer.end_of_cycle(step(woke_ns));
    if (timer.overruns() != timing_.overruns) {
      timing_.overruns = timer.overruns();
      log_.line(LogEvent::Level::kWarning, "loop overrun: %llu so far",
                static_cast<unsigned long long>(timing_.overruns));
    }
    heartbeat_.fetch_add(1, std::memory_order_relaxed);
  }
  publish_health();
  publish_status();
}

std::int64_t FeederLoop::step(std::int64_t now_ns) noexcept {
  const std::int64_t dt_ns = last_cycle_ns_ == 0 ? timing_.period_ns : now_ns - last_cycle_ns_;
  last_cycle_ns_ = now_ns;
  const auto now =
      canopen::TimePoint(std::chrono::duration_cast<canopen::Clock::duration>(std::chrono::nanoseconds(now_ns)));
  return cycle(now_ns, now, static_cast<double>(dt_ns) / 1e9);
}

std::int64_t FeederLoop::cycle(std::int64_t now_ns, canopen::TimePoint now, double dt_s) noexcept {
  // The cycle's one reading of the wall clock: its sample and the frames it sends are stamped with it.
  cycle_unix_ns_ = recorder::realtime_ns();
  if (flight_ != nullptr) flight_->begin_cycle(cycle_unix_ns_);
  read(now);
  const std::int64_t read_done_ns = rt::monotonic_ns();
  update(dt_s);
  const std::int64_t update_done_ns = rt::monotonic_ns();
  write(now);
  const std::int64_t write_done_ns = rt::monotonic_ns();
  timing_.read_time.record(read_done_ns - now_ns);
  timing_.update_time.record(update_done_ns - read_done_ns);
  timing_.write_time.record(write_done_ns - update_done_ns);
  ++timing_.cycles;
  if (timing_.cycles % health_every_cycles_ == 0) publish_health();
  record_sample();
  return write_done_ns;
}

void FeederLoop::record_sample() noexcept {
  if (flight_ == nullptr) return;
  recorder::LoopSampleRecord r;
  r.time_unix_ns = cycle_unix_ns_;
  r.cycle = timing_.cycles;
  r.lifecycle = to_string(lifecycle_);
  r.enabled = settings_.request.enabled;
  r.omega_asked_rpm = setpoint_.omega_asked_rpm;
  r.omega_cmd_rpm = setpoint_.omega_cmd_rpm;
  r.omega_rpm = plant_.omega_rpm;
  r.u_asked_mm_s = setpoint_.u_asked_mm_s;
  r.u_cmd_mm_s = setpoint_.u_cmd_mm_s;
  r.u_mm_s = plant_.u_mm_s;
  r.screw_torque_percent = screw_torque_percent_;
  r.traverse_torque_percent = traverse_.actual_torque_percent();
  r.rf = prediction_.rf;
  r.rf_crit = prediction_.rf_crit;
  r.margin = prediction_.margin;
  r.clamp_reason = control::to_string(setpoint_.clamp_reason);
  r.jam_phase = control::to_string(jam_out_.phase);
  r.screw_state = ds402::to_string(screw_.state());
  r.traverse_state = ds402::to_string(traverse_.state());
  r.model_version = model_version_;
  r.deposited_g = powder_.deposited_g;
  flight_->record(r);
}

// read: frames and timers of the bus, operator commands, new parameters.
void FeederLoop::read(canopen::TimePoint now) noexcept {
  if (start_alarm_.code != 0) {
    alarms_.emit(start_alarm_);
    start_alarm_.code = 0;
  }
  master_.poll(now);
  LoopParameters next;
  if (parameters_input_.take(next)) take_parameters(next);
  ModelCalibration calibration;
  if (calibration_input_.take(calibration)) take_calibration(calibration);
  dds::AlarmSample alarm;
  while (alarm_input_.try_pop(alarm)) alarms_.emit(alarm);
  while (main_alarm_input_.try_pop(alarm)) alarms_.emit(alarm);
  link_input_.take(link_);
  end_lost_sdos(now, 0, "no answer from the master in time");
  dds::CommandSample command;
  while (bridge_.pop_command(command)) handle_command(command, now);
}

// update: estimate, decide.
void FeederLoop::update(double dt_s) noexcept {
  lifecycle_time_s_ += dt_s;
  watch_bus_junk(dt_s);
  // Only accepted samples get here: the drives' intake holds the last good one in place of junk
  // (drivers/ds402/cia402_drive.cpp), so the model, the deposited mass, the jam supervisor and the
  // policy never see a corrupted frame.
  plant_.u_mm_s = traverse_.in_contact() ? traverse_.actual_speed_mm_s() : 0.0;
  plant_.omega_rpm = screw_.in_contact() ? screw_.actual_output_rpm() : 0.0;
  screw_torque_percent_ = screw_.actual_torque_percent();
  advance_lifecycle();

  // The model at the measured operating point (the twin's prediction).
  const double gap_mm = settings_.gap_mm;
  prediction_ = model_.evaluate({plant_.u_mm_s, std::max(0.0, plant_.omega_rpm), gap_mm});
  powder_.deposited_g += prediction_.mfr_g_s * (plant_.u_mm_s > 0.0 || plant_.omega_rpm > 0.0 ? dt_s : 0.0);
  powder_.travel_mm += std::max(0.0, plant_.u_mm_s) * dt_s;

  control::Override override_;
  if (lifecycle_ == Lifecycle::kRunning) {
    control::JamInputs jam_in;
    jam_in.screw_torque_percent = screw_torque_percent_;
    jam_in.screw_omega_rpm = plant_.omega_rpm;
    jam_in.omega_cmd_rpm = setpoint_.omega_cmd_rpm;
    jam_in.overload_alarm = screw_.overloaded();
    jam_in.drive_faulted = screw_.state() == ds402::State::kFault;
    jam_in.feeding = settings_.request.enabled && setpoint_.omega_cmd_rpm > 0.0;
    jam_out_ = jam_.update(jam_in, dt_s);
    if (jam_out_.request_fault_reset) screw_.fault_reset();
    switch (jam_out_.event) {
      case control::JamEvent::kDetected:
        ++jams_;
        request_recording(recorder::DumpCause::kJam);
        alarms_.raise(dds::AlarmSeverity::kError, alarm_code::kJamDetected, "screw", "screw_torque_percent",
                      "jam detected (%s) at omega %.1f rpm, U %.1f mm/s, torque %.0f %%: clearing, try %d of %ld",
                      jam_out_.cause, plant_.omega_rpm, plant_.u_mm_s, screw_torque_percent_, jam_out_.tries,
                      parameters_.jam.max_tries);
        break;
      case control::JamEvent::kCleared:
        alarms_.raise(dds::AlarmSeverity::kWarning, alarm_code::kJamCleared, "screw", "",
                      "jam cleared by reverse and forward turns; feeding resumes at most %.1f rpm",
                      jam_out_.omega_cap_rpm);
        break;
      case control::JamEvent::kLockedOut:
        // One jam too many is a new jam; a clearing that failed (the screw did not stop, a drive fault) is not.
        if (jam_out_.tries > parameters_.jam.max_tries) ++jams_;
        request_recording(recorder::DumpCause::kJam);
        settings_.request.enabled = false;
        alarms_.raise(dds::AlarmSeverity::kCritical, alarm_code::kJamLockedOut, "screw", "",
                      "jam not cleared (%s), try %d: safe stop, waiting for the operator's clear-jam", jam_out_.cause,
                      jam_out_.tries);
        break;
      case control::JamEvent::kOperatorCleared:
      case control::JamEvent::kNone: break;
    }
    override_.safe_stop = jam_out_.safe_stop;
    override_.screw_owned = jam_out_.screw_owned;
    override_.screw_omega_rpm = jam_out_.screw_omega_rpm;
    override_.omega_cap_rpm = jam_out_.omega_cap_rpm;
  } else if (lifecycle_ == Lifecycle::kSafeStop) {
    override_.safe_stop = true;
  }

  if (policy_in_control(lifecycle_)) {
    setpoint_ = policy_.update(model_, gap_mm, settings_.request, plant_, override_, dt_s);
  } else {
    setpoint_ = control::Setpoint{};
    setpoint_.clamp_reason = control::ClampReason::kDisabled;
  }
}

// write: targets for the next SYNC (both drives in the same period), then telemetry.
void FeederLoop::write(canopen::TimePoint now) noexcept {
  screw_.set_target_output_rpm(setpoint_.omega_cmd_rpm);
  traverse_.set_target_speed_mm_s(setpoint_.u_cmd_mm_s);
  master_.sync_and_write(now);
  publish_telemetry();
  publish_status();
}

// ---- telemetry ------------------------------------------------------------------------------

void FeederLoop::publish_telemetry() {
  bridge_.push_drive_state(drive_state_sample(screw_, setpoint_.omega_cmd_rpm));
  bridge_.push_drive_state(
      drive_state_sample(traverse_, asda_a2::mm_s_to_output_rpm(traverse_.profile(), setpoint_.u_cmd_mm_s)));
  bridge_.push_setpoint(setpoint_sample(timing_.cycles, wire_lifecycle(lifecycle_), settings_, setpoint_, plant_));
  bridge_.push_prediction(
      prediction_sample(plant_, settings_, parameters_, prediction_, model_version_, calibration_, powder_));
}

void FeederLoop::publish_health() {
  dds::LoopHealthSample health = health_sample(timing_, wire_bus_state(bus_state_, options_.simulated_bus), bus_junk());
  // rtnetlink's counters are the controller's now; an error frame's are those of the last change.
  const can::ErrorCounters counters = link_.counters.known ? link_.counters : master_.bus().error_counters();
  health.error_counters_known = counters.known;
  health.tx_error_count = counters.tx;
  health.rx_error_count = counters.rx;
  health.bus_off_restarts = link_.bus_off_restarts;
  bridge_.push_health(health);
}

void FeederLoop::publish_status() {
  LoopStatus st;
  st.lifecycle = lifecycle_;
  st.enabled = settings_.request.enabled;
  st.omega_cmd_rpm = setpoint_.omega_cmd_rpm;
  st.omega_rpm = plant_.omega_rpm;
  st.u_cmd_mm_s = setpoint_.u_cmd_mm_s;
  st.u_mm_s = plant_.u_mm_s;
  st.rf = prediction_.rf;
  st.rf_crit = prediction_.rf_crit;
  st.margin = prediction_.margin;
  st.gap_mm = settings_.gap_mm;
  st.powder_name = parameters_.powder().name;
  st.clamp_reason = setpoint_.clamp_reason;
  st.jam_phase = jam_out_.phase;
  st.jam_tries = jam_out_.tries;
  st.jams = jams_;
  st.cycles = timing_.cycles;
  st.overruns = timing_.overruns;
  st.deposited_g = powder_.deposited_g;
  st.alarms = alarms_.raised();
  st.bus_junk = bus_junk();
  st.bus_state = bus_state_;
  st.parameters_version = parameters_.version;
  st.model_version = model_version_;
  st.failure = failure_;
  status_.store(st);
}

}  // namespace afsd::daemon
