#include "daemon/feeder_loop.hpp"

#include <cmath>
#include <cstdarg>

#include "daemon/rt/cycle_timer.hpp"
#include "daemon/rt/realtime_setup.hpp"

namespace afsd::daemon {

const char* to_string(Lifecycle lifecycle) {
  switch (lifecycle) {
    case Lifecycle::kBooting: return "booting";
    case Lifecycle::kEnabling: return "enabling";
    case Lifecycle::kRunning: return "running";
    case Lifecycle::kSafeStop: return "safe_stop";
    case Lifecycle::kStopping: return "stopping";
    case Lifecycle::kStopped: return "stopped";
    case Lifecycle::kFailed: return "failed";
  }
  return "unknown";
}

namespace {

const char* role_name(dds::DriveRole role) { return role == dds::DriveRole::kScrew ? "screw" : "traverse"; }

dds::Cia402State wire_state(ds402::State s) {
  switch (s) {
    case ds402::State::kNotReadyToSwitchOn: return dds::Cia402State::kNotReadyToSwitchOn;
    case ds402::State::kSwitchOnDisabled: return dds::Cia402State::kSwitchOnDisabled;
    case ds402::State::kReadyToSwitchOn: return dds::Cia402State::kReadyToSwitchOn;
    case ds402::State::kSwitchedOn: return dds::Cia402State::kSwitchedOn;
    case ds402::State::kOperationEnabled: return dds::Cia402State::kOperationEnabled;
    case ds402::State::kQuickStopActive: return dds::Cia402State::kQuickStopActive;
    case ds402::State::kFaultReactionActive: return dds::Cia402State::kFaultReactionActive;
    case ds402::State::kFault: return dds::Cia402State::kFault;
    case ds402::State::kUnknown: return dds::Cia402State::kUnknown;
  }
  return dds::Cia402State::kUnknown;
}

dds::BusState wire_bus_state(can::BusState s, bool simulated) {
  if (simulated && s == can::BusState::kErrorActive) return dds::BusState::kSimulated;
  switch (s) {
    case can::BusState::kErrorActive: return dds::BusState::kErrorActive;
    case can::BusState::kErrorWarning: return dds::BusState::kErrorWarning;
    case can::BusState::kErrorPassive: return dds::BusState::kErrorPassive;
    case can::BusState::kBusOff: return dds::BusState::kBusOff;
    case can::BusState::kDown: return dds::BusState::kBusOff;
  }
  return dds::BusState::kUnknown;
}

bool bus_usable(can::BusState s) { return s != can::BusState::kBusOff && s != can::BusState::kDown; }

}  // namespace

// ---- drive events (inside Master::poll(), loop thread) -----------------------------------------

void LoopDrive::on_boot(const canopen::BootResult& result) {
  boot_done_ = true;
  boot_ok_ = result.ok();
  operational_ = result.ok();
  loop_.drive_booted(*this, result);
}

void LoopDrive::on_nmt_state(canopen::NmtState state) {
  if (!operational_ || state == canopen::NmtState::kOperational) return;
  operational_ = false;  // the master un-booted it: no PDOs until it is booted again
  loop_.drive_left_operational(*this, state);
}

void LoopDrive::on_heartbeat_lost(canopen::TimePoint last_seen, canopen::TimePoint now) {
  heartbeat_lost_ = true;
  loop_.drive_heartbeat(*this, true, std::chrono::duration<double, std::milli>(now - last_seen).count());
}

void LoopDrive::on_heartbeat_regained(canopen::TimePoint) {
  heartbeat_lost_ = false;
  loop_.drive_heartbeat(*this, false, 0.0);
}

void LoopDrive::on_emcy(const canopen::Emcy& emcy, canopen::TimePoint) {
  const asda_a2::Alarm* alarm = asda_a2::find_alarm(emcy.code);
  if (alarm != nullptr && alarm->jam_signature) overload_emcy_ = true;
  if (emcy.code == 0) overload_emcy_ = false;
  loop_.drive_emcy(*this, emcy);
}

void LoopDrive::on_bus_state(can::BusState previous, can::BusState current) {
  // Every driver hears the bus state; the screw drive speaks for the bus.
  if (role_ == dds::DriveRole::kScrew) loop_.bus_state_changed(previous, current);
}

void LoopDrive::on_state_change(ds402::State previous, ds402::State current, canopen::TimePoint) {
  loop_.drive_state_changed(*this, previous, current);
}

void LoopDrive::on_error_code(std::uint16_t, std::uint16_t current, canopen::TimePoint) {
  loop_.drive_error_code(*this, current);
}

// ---- set-up -------------------------------------------------------------------------------------

FeederLoop::FeederLoop(canopen::Master& master, dds::DdsBridge& bridge, const asda_a2::Profile& screw_profile,
                       canopen::NodeId screw_node, const asda_a2::Profile& traverse_profile,
                       canopen::NodeId traverse_node, const LoopParameters& initial, const LoopOptions& options)
    : master_(master),
      bridge_(bridge),
      options_(options),
      screw_(*this, dds::DriveRole::kScrew, screw_node, screw_profile),
      traverse_(*this, dds::DriveRole::kTraverse, traverse_node, traverse_profile),
      parameters_(initial),
      model_version_(initial.version),
      model_(initial.model()),
      policy_(initial.limits),
      jam_(initial.jam),
      period_ns_(static_cast<std::int64_t>(1e9 / options.loop_rate_hz)),
      parameters_input_(initial) {
  settings_.gap_mm = initial.gap_mm;
  settings_.powder_index = initial.powder_index;
  health_every_cycles_ =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(options.loop_rate_hz / initial.health_rate_hz));
  master_.add_driver(screw_);
  master_.add_driver(traverse_);
  publish_status();
}

// ---- the loop -------------------------------------------------------------------------------

void FeederLoop::run(const std::atomic<bool>& stop_requested) {
  std::string warning;
  fifo_ = rt::make_thread_fifo(options_.rt_priority, warning);
  if (!fifo_) log(LogEvent::Level::kWarning, "%s", warning.c_str());
  memory_locked_ = rt::lock_memory(warning);
  if (!memory_locked_) log(LogEvent::Level::kWarning, "%s", warning.c_str());
  rt::prefault_stack();

  rt::CycleTimer timer(period_ns_);
  timer.start(rt::monotonic_ns());
  master_.boot(canopen::Clock::now());
  bool stop_seen = false;

  while (lifecycle_ != Lifecycle::kStopped && lifecycle_ != Lifecycle::kFailed) {
    const std::int64_t latency_ns = timer.wait();
    wake_latency_.record(latency_ns);
    if (stop_requested.load(std::memory_order_relaxed) && !stop_seen) {
      stop_seen = true;
      const bool in_control =
          lifecycle_ == Lifecycle::kRunning || lifecycle_ == Lifecycle::kSafeStop || lifecycle_ == Lifecycle::kEnabling;
      lifecycle_ = in_control ? Lifecycle::kStopping : Lifecycle::kStopped;
      lifecycle_time_s_ = 0.0;
      settings_.request.enabled = false;
      log(LogEvent::Level::kInfo, "stop requested: omega to zero, then U, then the drives disabled");
    }
    step(rt::monotonic_ns());
    timer.end_of_cycle(rt::monotonic_ns());
    if (timer.overruns() != overruns_) {
      overruns_ = timer.overruns();
      log(LogEvent::Level::kWarning, "loop overrun: %llu so far", static_cast<unsigned long long>(overruns_));
    }
    heartbeat_.fetch_add(1, std::memory_order_relaxed);
  }
  publish_health();
  publish_status();
}

void FeederLoop::step(std::int64_t now_ns) {
  const std::int64_t dt_ns = last_cycle_ns_ == 0 ? period_ns_ : now_ns - last_cycle_ns_;
  last_cycle_ns_ = now_ns;
  const auto now =
      canopen::TimePoint(std::chrono::duration_cast<canopen::Clock::duration>(std::chrono::nanoseconds(now_ns)));
  cycle(now_ns, now, static_cast<double>(dt_ns) / 1e9);
}

void FeederLoop::cycle(std::int64_t now_ns, canopen::TimePoint now, double dt_s) {
  read(now);
  const std::int64_t read_done_ns = rt::monotonic_ns();
  update(dt_s);
  const std::int64_t update_done_ns = rt::monotonic_ns();
  write(now);
  const std::int64_t write_done_ns = rt::monotonic_ns();
  read_time_.record(read_done_ns - now_ns);
  update_time_.record(update_done_ns - read_done_ns);
  write_time_.record(write_done_ns - update_done_ns);
  ++cycles_;
  if (cycles_ % health_every_cycles_ == 0) publish_health();
}

// read: frames and timers of the bus, operator commands, new parameters.
void FeederLoop::read(canopen::TimePoint now) {
  master_.poll(now);
  LoopParameters next;
  if (parameters_input_.take(next)) take_parameters(next);
  ModelCalibration calibration;
  if (calibration_input_.take(calibration)) take_calibration(calibration);
  dds::AlarmSample alarm;
  while (alarm_input_.try_pop(alarm)) emit_alarm(alarm);
  dds::CommandSample command;
  while (bridge_.pop_command(command)) handle_command(command, now);
}

// update: estimate, decide.
void FeederLoop::update(double dt_s) {
  lifecycle_time_s_ += dt_s;
  plant_.u_mm_s = traverse_.in_contact() ? traverse_.actual_speed_mm_s() : 0.0;
  plant_.omega_rpm = screw_.in_contact() ? screw_.actual_output_rpm() : 0.0;
  screw_torque_percent_ = screw_.actual_torque_percent();
  advance_lifecycle();

  // The model at the measured operating point (the twin's prediction).
  const double gap_mm = settings_.gap_mm;
  prediction_ = model_.evaluate({plant_.u_mm_s, std::max(0.0, plant_.omega_rpm), gap_mm});
  deposited_g_ += prediction_.mfr_g_s * (plant_.u_mm_s > 0.0 || plant_.omega_rpm > 0.0 ? dt_s : 0.0);
  travel_mm_ += std::max(0.0, plant_.u_mm_s) * dt_s;

  control::Override override_;
  const bool in_control =
      lifecycle_ == Lifecycle::kRunning || lifecycle_ == Lifecycle::kStopping || lifecycle_ == Lifecycle::kSafeStop;
  if (lifecycle_ == Lifecycle::kRunning) {
    control::JamInputs jam_in;
    jam_in.screw_torque_percent = screw_torque_percent_;
    jam_in.screw_omega_rpm = plant_.omega_rpm;
    jam_in.omega_cmd_rpm = setpoint_.omega_cmd_rpm;
    jam_in.overload_alarm = screw_.overloaded();
    jam_in.drive_faulted = screw_.state() == ds402::State::kFault;
    jam_in.feeding = settings_.request.enabled && setpoint_.omega_cmd_rpm > 0.0;
    jam_out_ = jam_.update(jam_in, dt_s);
    if (jam_out_.request_fault_reset) {
      screw_.fault_reset();
      screw_.clear_overload_emcy();
    }
    switch (jam_out_.event) {
      case control::JamEvent::kDetected:
        ++jams_;
        raise(dds::AlarmSeverity::kError, alarm_code::kJamDetected, "screw", "screw_torque_percent",
              "jam detected (%s) at omega %.1f rpm, U %.1f mm/s, torque %.0f %%: clearing, try %d of %ld",
              jam_out_.cause, plant_.omega_rpm, plant_.u_mm_s, screw_torque_percent_, jam_out_.tries,
              parameters_.jam.max_tries);
        break;
      case control::JamEvent::kCleared:
        raise(dds::AlarmSeverity::kWarning, alarm_code::kJamCleared, "screw", "",
              "jam cleared by reverse and forward turns; feeding resumes at most %.1f rpm", jam_out_.omega_cap_rpm);
        break;
      case control::JamEvent::kLockedOut:
        ++jams_;
        settings_.request.enabled = false;
        raise(dds::AlarmSeverity::kCritical, alarm_code::kJamLockedOut, "screw", "",
              "jam not cleared after %d tries (%s): safe stop, waiting for the operator's clear-jam", jam_out_.tries,
              jam_out_.cause);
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

  if (in_control) {
    setpoint_ = policy_.update(model_, gap_mm, settings_.request, plant_, override_, dt_s);
  } else {
    setpoint_ = control::Setpoint{};
    setpoint_.clamp_reason = control::ClampReason::kDisabled;
  }
}

// write: targets for the next SYNC (both drives in the same period), then telemetry.
void FeederLoop::write(canopen::TimePoint now) {
  screw_.set_target_output_rpm(setpoint_.omega_cmd_rpm);
  traverse_.set_target_speed_mm_s(setpoint_.u_cmd_mm_s);
  master_.sync_and_write(now);
  publish_telemetry();
  publish_status();
}

// ---- lifecycle and faults ---------------------------------------------------------------------

bool FeederLoop::fault_present() const {
  const bool screw_fault = screw_.state() == ds402::State::kFault && jam_out_.phase == control::JamPhase::kMonitoring &&
                           !screw_.overloaded();
  return !screw_.heartbeat_ok() || !traverse_.heartbeat_ok() || !bus_usable(bus_state_) || screw_fault ||
         traverse_.state() == ds402::State::kFault;
}

void FeederLoop::enter_safe_stop(const char* why) {
  if (lifecycle_ == Lifecycle::kSafeStop) return;
  lifecycle_ = Lifecycle::kSafeStop;
  lifecycle_time_s_ = 0.0;
  drives_disabled_ = false;
  settings_.request.enabled = false;
  failure_.set(why);
  raise(dds::AlarmSeverity::kCritical, alarm_code::kDriveFault, "daemon", "", "safe stop: %s", why);
}

bool FeederLoop::disable_drives_once_stopped(bool stopped) {
  if (drives_disabled_ || !(stopped || lifecycle_time_s_ > options_.stop_timeout_s)) return false;
  screw_.disable();
  traverse_.disable();
  drives_disabled_ = true;
  return true;
}

void FeederLoop::advance_lifecycle() {
  const bool stopped = std::abs(plant_.omega_rpm) < parameters_.limits.stopped_omega_rpm &&
                       std::abs(plant_.u_mm_s) < 0.01 && setpoint_.u_cmd_mm_s == 0.0;
  switch (lifecycle_) {
    case Lifecycle::kBooting:
      if (screw_.boot_done() && traverse_.boot_done()) {
        if (screw_.boot_ok() && traverse_.boot_ok()) {
          screw_.enable();
          traverse_.enable();
          lifecycle_ = Lifecycle::kEnabling;
          lifecycle_time_s_ = 0.0;
          log(LogEvent::Level::kInfo, "both drives booted; enabling (CiA 402 to Operation Enabled)");
        } else {
          lifecycle_ = Lifecycle::kFailed;
        }
      }
      break;
    case Lifecycle::kEnabling:
      if (screw_.state() == ds402::State::kOperationEnabled && traverse_.state() == ds402::State::kOperationEnabled) {
        lifecycle_ = Lifecycle::kRunning;
        lifecycle_time_s_ = 0.0;
        failure_.set("");
        ready_.store(true, std::memory_order_release);
        log(LogEvent::Level::kInfo, "drives in Operation Enabled: the loop is in control");
      } else if (lifecycle_time_s_ > options_.enable_timeout_s) {
        if (ready_.load()) {
          enter_safe_stop("the drives did not reach Operation Enabled after a restart");
        } else {
          failure_.set("the drives did not reach Operation Enabled in time");
          lifecycle_ = Lifecycle::kFailed;
        }
      }
      break;
    case Lifecycle::kRunning: {
      if (!fault_present() && screw_.operational() && traverse_.operational()) break;
      if (!screw_.heartbeat_ok()) enter_safe_stop("lost heartbeat of the screw drive");
      else if (!traverse_.heartbeat_ok()) enter_safe_stop("lost heartbeat of the traverse drive");
      else if (!screw_.operational()) enter_safe_stop("the screw drive left NMT operational");
      else if (!traverse_.operational()) enter_safe_stop("the traverse drive left NMT operational");
      else if (!bus_usable(bus_state_)) enter_safe_stop("CAN bus off or down");
      else if (screw_.state() == ds402::State::kFault) enter_safe_stop("screw drive fault");
      else enter_safe_stop("traverse drive fault");
      break;
    }
    case Lifecycle::kSafeStop:
      // Screw first (the policy holds U while the screw turns), then both drives disabled.
      disable_drives_once_stopped(stopped);
      break;
    case Lifecycle::kStopping:
      if (disable_drives_once_stopped(stopped)) {
        lifecycle_time_s_ = 0.0;
      } else if (drives_disabled_) {
        const bool screw_off = screw_.state() != ds402::State::kOperationEnabled || !screw_.in_contact();
        const bool traverse_off = traverse_.state() != ds402::State::kOperationEnabled || !traverse_.in_contact();
        if ((screw_off && traverse_off) || lifecycle_time_s_ > 1.0) lifecycle_ = Lifecycle::kStopped;
      }
      break;
    case Lifecycle::kStopped:
    case Lifecycle::kFailed: break;
  }
}

void FeederLoop::drive_booted(LoopDrive& drive, const canopen::BootResult& result) {
  if (result.ok()) {
    log(LogEvent::Level::kInfo, "%s drive (node %u) booted after %d attempt(s)", role_name(drive.role()),
        drive.node_id(), result.attempts);
    return;
  }
  failure_.set(canopen::to_string(result.status));
  raise(dds::AlarmSeverity::kCritical, alarm_code::kBootFailed, role_name(drive.role()), "",
        "%s drive (node %u) did not boot: %s (object 0x%04X:%u, abort 0x%08X, wrote 0x%X, read back 0x%X, %d "
        "attempts)",
        role_name(drive.role()), drive.node_id(), canopen::to_string(result.status), result.index, result.sub,
        result.abort_code, result.written, result.read_back, result.attempts);
}

void FeederLoop::drive_left_operational(LoopDrive& drive, canopen::NmtState state) {
  raise(dds::AlarmSeverity::kCritical, alarm_code::kDriveNotOperational, role_name(drive.role()), "",
        "%s drive (node %u) left NMT operational for %s: it takes no targets until booted again (enable boots it)",
        role_name(drive.role()), drive.node_id(), canopen::to_string(state));
}

void FeederLoop::drive_heartbeat(LoopDrive& drive, bool lost, double silent_ms) {
  if (lost) {
    raise(dds::AlarmSeverity::kCritical, alarm_code::kHeartbeatLost, role_name(drive.role()), "",
          "lost heartbeat of the %s drive (node %u): none for %.1f ms", role_name(drive.role()), drive.node_id(),
          silent_ms);
  } else {
    clear_alarm(alarm_code::kHeartbeatLost, role_name(drive.role()));
    raise(dds::AlarmSeverity::kInfo, alarm_code::kHeartbeatRegained, role_name(drive.role()), "",
          "heartbeat of the %s drive (node %u) is back", role_name(drive.role()), drive.node_id());
  }
}

void FeederLoop::drive_emcy(LoopDrive& drive, const canopen::Emcy& emcy) {
  if (emcy.code == 0) {
    clear_alarm(alarm_code::kDriveEmcy, role_name(drive.role()));
    return;
  }
  const asda_a2::Alarm* alarm = asda_a2::find_alarm(emcy.code);
  raise(alarm != nullptr && alarm->jam_signature ? dds::AlarmSeverity::kWarning : dds::AlarmSeverity::kError, emcy.code,
        role_name(drive.role()), "", "EMCY 0x%04X from the %s drive: %s %s", emcy.code, role_name(drive.role()),
        alarm != nullptr ? alarm->id : "", alarm != nullptr ? alarm->name : canopen::emcy_class_text(emcy.code));
}

void FeederLoop::drive_state_changed(LoopDrive& drive, ds402::State previous, ds402::State current) {
  log(LogEvent::Level::kInfo, "%s drive: %s -> %s", role_name(drive.role()), ds402::to_string(previous),
      ds402::to_string(current));
}

void FeederLoop::drive_error_code(LoopDrive& drive, std::uint16_t current) {
  if (current == 0) return;
  const asda_a2::Alarm* alarm = asda_a2::find_alarm(current);
  log(LogEvent::Level::kWarning, "%s drive error code 0x%04X %s", role_name(drive.role()), current,
      alarm != nullptr ? alarm->name : "(not in the ASD-A2 table)");
}

void FeederLoop::bus_state_changed(can::BusState previous, can::BusState current) {
  bus_state_ = current;
  raise(bus_usable(current) ? dds::AlarmSeverity::kWarning : dds::AlarmSeverity::kCritical, alarm_code::kBusState,
        "can", "", "CAN bus %s -> %s", can::to_string(previous), can::to_string(current));
}

// ---- commands and parameters ------------------------------------------------------------------

void FeederLoop::handle_command(const dds::CommandSample& command, canopen::TimePoint now) {
  CommandContext context;
  context.running = lifecycle_ == Lifecycle::kRunning;
  context.safe_stopped = lifecycle_ == Lifecycle::kSafeStop;
  context.fault_present = fault_present();
  context.jam_locked_out = jam_out_.phase == control::JamPhase::kLockedOut;

  const std::size_t powder_before = settings_.powder_index;
  const double gap_before = settings_.gap_mm;
  const CommandOutcome outcome = apply_command(command, parameters_, context, settings_);
  if (!bridge_.push_reply(dds::make_reply(command, outcome.accepted, outcome.field.view(), outcome.reason.view()))) {
    log(LogEvent::Level::kWarning, "reply to command %llu lost: reply queue full",
        static_cast<unsigned long long>(command.command_id));
  }
  if (outcome.accepted) {
    log(LogEvent::Level::kInfo, "command %llu from '%s' (%s) accepted",
        static_cast<unsigned long long>(command.command_id), command.sender.data, dds::to_string(command.kind));
  } else {
    raise(dds::AlarmSeverity::kWarning, alarm_code::kCommandRejected, "command", outcome.field.data,
          "command %llu from '%s' (%s) rejected: %s: %s", static_cast<unsigned long long>(command.command_id),
          command.sender.data, dds::to_string(command.kind), outcome.field.data, outcome.reason.data);
    return;
  }
  if (outcome.clear_jam) {
    jam_.operator_clear();
    jam_out_ = control::JamOutputs{};
    clear_alarm(alarm_code::kJamLockedOut, "screw");
  }
  if (outcome.restart_drives) {
    bool reboot = false;
    for (LoopDrive* drive : {&screw_, &traverse_}) {
      if (drive->operational()) continue;
      drive->reboot_started();  // kBooting enables both once it is booted
      master_.boot_node(drive->node_id(), now);
      reboot = true;
    }
    screw_.fault_reset();
    traverse_.fault_reset();
    screw_.enable();
    traverse_.enable();
    drives_disabled_ = false;
    lifecycle_ = reboot ? Lifecycle::kBooting : Lifecycle::kEnabling;
    lifecycle_time_s_ = 0.0;
  }
  if (outcome.ack_alarm) {
    for (auto& a : active_alarms_) {
      if (a.code != 0 && (outcome.ack_code == 0 || a.code == outcome.ack_code)) clear_alarm(a.code, a.source.data);
    }
  }
  if (settings_.powder_index != powder_before || settings_.gap_mm != gap_before) {
    parameters_.powder_index = settings_.powder_index;
    parameters_.gap_mm = settings_.gap_mm;
    model_ = parameters_.model();
    log(LogEvent::Level::kInfo, "now powder %s, gap %.3f mm", parameters_.powder().name.data, settings_.gap_mm);
  }
}

void FeederLoop::take_parameters(const LoopParameters& next) {
  parameters_ = next;
  settings_.gap_mm = next.gap_mm;
  settings_.powder_index = next.powder_index;
  // A reload brings the powder files' coefficients; the calibration is newer knowledge and stays.
  apply_calibration();
  ++model_version_;
  policy_.set_limits(next.limits);
  log(LogEvent::Level::kInfo, "parameters version %u in use (powder %s, gap %.3f mm), model version %u", next.version,
      next.powder().name.data, next.gap_mm, model_version_);
}

void FeederLoop::take_calibration(const ModelCalibration& next) {
  calibration_ = next;
  apply_calibration();
  ++model_version_;
  log(LogEvent::Level::kInfo,
      "calibration %u for powder %s in use: phi_gap %.4f, phi_screw_eta %.4f (model version %u)", next.version,
      next.powder_name.data, next.mfr.phi_gap, next.mfr.phi_screw_eta, model_version_);
}

void FeederLoop::apply_calibration() {
  if (calibration_.version != 0) {
    const std::size_t i = parameters_.find_powder(calibration_.powder_name.view());
    if (i < parameters_.powder_count) parameters_.powders[i].mfr = calibration_.mfr;
  }
  model_ = parameters_.model();
}

// ---- telemetry ------------------------------------------------------------------------------

void FeederLoop::publish_telemetry() {
  for (const LoopDrive* drive : {&screw_, &traverse_}) {
    dds::DriveStateSample d;
    d.node_id = drive->node_id();
    d.role = drive->role();
    d.cia402_state = wire_state(drive->state());
    d.statusword = drive->feedback().statusword;
    d.velocity_rpm = drive->actual_output_rpm();
    d.velocity_target_rpm = drive == &screw_ ? setpoint_.omega_cmd_rpm
                                             : asda_a2::mm_s_to_output_rpm(traverse_.profile(), setpoint_.u_cmd_mm_s);
    d.torque_percent = drive->actual_torque_percent();
    d.error_code = drive->feedback().error_code;
    const asda_a2::Alarm* alarm = drive->alarm();
    d.alarm_name.set(alarm != nullptr ? alarm->id : "");
    d.heartbeat_ok = drive->heartbeat_ok();
    bridge_.push_drive_state(d);
  }

  dds::SetpointSample s;
  s.cycle = cycles_;
  s.enabled = settings_.request.enabled;
  s.target_mode = settings_.request.mfr_mode ? dds::TargetMode::kMfr : dds::TargetMode::kOmega;
  s.omega_asked_rpm = setpoint_.omega_asked_rpm;
  s.omega_cmd_rpm = setpoint_.omega_cmd_rpm;
  s.omega_measured_rpm = plant_.omega_rpm;
  s.u_asked_mm_s = setpoint_.u_asked_mm_s;
  s.u_cmd_mm_s = setpoint_.u_cmd_mm_s;
  s.u_measured_mm_s = plant_.u_mm_s;
  s.mfr_target_g_s = settings_.request.mfr_mode ? settings_.request.mfr_g_s : 0.0;
  s.gap_mm = settings_.gap_mm;
  s.clamp_reason = setpoint_.clamp_reason;
  bridge_.push_setpoint(s);

  dds::PredictionSample p;
  p.u_basis_mm_s = plant_.u_mm_s;
  p.omega_basis_rpm = plant_.omega_rpm;
  p.gap_mm = settings_.gap_mm;
  p.powder_name = parameters_.powder().name;
  p.rf = prediction_.rf;  // +inf when the gap takes nothing away
  p.rf_crit = prediction_.rf_crit;
  p.omega_jam_rpm = prediction_.omega_jam_rpm;
  p.omega_knee_rpm = prediction_.omega_knee_rpm;
  p.mfr_g_s = prediction_.mfr_g_s;
  p.nmfr_mm_s = prediction_.nmfr_mm_s;
  p.margin = prediction_.margin;
  p.jam_predicted = prediction_.jammed && plant_.omega_rpm > parameters_.limits.stopped_omega_rpm;
  p.model_version = model_version_;
  p.phi_gap = parameters_.powder().mfr.phi_gap;
  p.phi_screw_eta = parameters_.powder().mfr.phi_screw_eta;
  if (calibration_.version != 0 && calibration_.powder_name.view() == parameters_.powder().name.view()) {
    p.phi_gap_fitted = calibration_.phi_gap.fitted;
    p.phi_gap_points = calibration_.phi_gap.branch_points;
    p.phi_gap_std_error = calibration_.phi_gap.std_error;
    p.phi_screw_eta_fitted = calibration_.phi_screw_eta.fitted;
    p.phi_screw_eta_points = calibration_.phi_screw_eta.branch_points;
    p.phi_screw_eta_std_error = calibration_.phi_screw_eta.std_error;
    p.rf_crit_dem = calibration_.rf_crit_dem;
  }
  p.deposited_g = deposited_g_;
  p.travel_mm = travel_mm_;
  p.deposited_g_per_mm = travel_mm_ > 0.0 ? deposited_g_ / travel_mm_ : 0.0;
  bridge_.push_prediction(p);
}

void FeederLoop::publish_health() {
  dds::LoopHealthSample h;
  h.period_us = static_cast<double>(period_ns_) / 1000.0;
  const rt::LatencySummary wake = wake_latency_.summary();
  h.wake_latency_min_us = wake.min_us;
  h.wake_latency_mean_us = wake.mean_us;
  h.wake_latency_p99_us = wake.p99_us;
  h.wake_latency_max_us = wake.max_us;
  const rt::LatencySummary r = read_time_.summary();
  const rt::LatencySummary u = update_time_.summary();
  const rt::LatencySummary w = write_time_.summary();
  h.read_mean_us = r.mean_us;
  h.read_max_us = r.max_us;
  h.update_mean_us = u.mean_us;
  h.update_max_us = u.max_us;
  h.write_mean_us = w.mean_us;
  h.write_max_us = w.max_us;
  h.overruns = overruns_;
  h.cycles = cycles_;
  h.bus_state = wire_bus_state(bus_state_, options_.simulated_bus);
  h.sched_policy.set(fifo_ ? "SCHED_FIFO" : "SCHED_OTHER");
  h.sched_priority = fifo_ ? options_.rt_priority : 0;
  h.memory_locked = memory_locked_;
  bridge_.push_health(h);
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
  st.cycles = cycles_;
  st.overruns = overruns_;
  st.deposited_g = deposited_g_;
  st.bus_state = bus_state_;
  st.parameters_version = parameters_.version;
  st.model_version = model_version_;
  st.failure = failure_;
  status_.store(st);
}

void FeederLoop::raise(dds::AlarmSeverity severity, std::uint32_t code, const char* source, const char* field,
                       const char* format, ...) {
  dds::AlarmSample a;
  a.severity = severity;
  a.code = code;
  a.source.set(source);
  a.field.set(field);
  va_list args;
  va_start(args, format);
  a.message.vformat(format, args);
  va_end(args);
  emit_alarm(a);
}

void FeederLoop::emit_alarm(dds::AlarmSample& a) {
  a.alarm_id = next_alarm_id_++;
  a.active = a.severity != dds::AlarmSeverity::kInfo;
  bridge_.push_alarm(a);
  if (a.active) {
    ActiveAlarm* slot = &active_alarms_[a.alarm_id % active_alarms_.size()];
    for (auto& existing : active_alarms_) {
      if (existing.code == a.code && existing.source.view() == a.source.view()) slot = &existing;
    }
    slot->code = a.code;
    slot->source = a.source;
  }
  log(a.severity >= dds::AlarmSeverity::kError     ? LogEvent::Level::kError
      : a.severity == dds::AlarmSeverity::kWarning ? LogEvent::Level::kWarning
                                                   : LogEvent::Level::kInfo,
      "alarm 0x%04X [%s] %s", a.code, a.source.data, a.message.data);
}

void FeederLoop::clear_alarm(std::uint32_t code, const char* source) {
  for (auto& a : active_alarms_) {
    if (a.code != code || a.source.view() != std::string_view(source)) continue;
    dds::AlarmSample cleared;
    cleared.alarm_id = next_alarm_id_++;
    cleared.severity = dds::AlarmSeverity::kInfo;
    cleared.code = code;
    cleared.source = a.source;
    cleared.message.set("cleared");
    cleared.active = false;
    bridge_.push_alarm(cleared);
    a.code = 0;
  }
}

void FeederLoop::log(LogEvent::Level level, const char* format, ...) {
  LogEvent e;
  e.level = level;
  va_list args;
  va_start(args, format);
  e.text.vformat(format, args);
  va_end(args);
  log_queue_.try_push(e);
}

}  // namespace afsd::daemon
