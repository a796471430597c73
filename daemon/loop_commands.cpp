// FeederLoop, the operator's commands (validated by apply_command() in commands.cpp, carried out here)
// and new parameters or a calibration from the reload and the DEM threads. The cycle is in feeder_loop.cpp.
#include "daemon/feeder_loop.hpp"

namespace afsd::daemon {

void FeederLoop::handle_command(const dds::CommandSample& command, canopen::TimePoint now) {
  CommandContext context;
  context.running = lifecycle_ == Lifecycle::kRunning;
  context.safe_stopped = lifecycle_ == Lifecycle::kSafeStop;
  // A drive in Fault does not refuse an enable: only the fault reset the enable sends tells whether
  // its cause is gone (if not, the drive stays in Fault and the enable times out into a safe stop).
  context.fault_present = link_fault_present();
  context.jam_locked_out = jam_out_.phase == control::JamPhase::kLockedOut;
  context.screw_node = screw_.node_id();
  context.traverse_node = traverse_.node_id();
  context.drives_booted = lifecycle_ == Lifecycle::kRunning || lifecycle_ == Lifecycle::kSafeStop;
  context.axes_standing = axes_standing();

  const std::size_t powder_before = settings_.powder_index;
  const double gap_before = settings_.gap_mm;
  CommandOutcome outcome = apply_command(command, parameters_, context, settings_);
  if (outcome.accepted && outcome.sdo) start_sdo(command, outcome, now);
  recorder::CommandEvent event;
  event.command = command;
  event.accepted = outcome.accepted;
  event.field = outcome.field;
  event.reason = outcome.reason;
  log_event(event);
  // An SDO transfer under way is answered when it ends (finish_sdo()).
  const bool reply_now = !(outcome.accepted && outcome.sdo);
  if (reply_now &&
      !bridge_.push_reply(dds::make_reply(command, outcome.accepted, outcome.field.view(), outcome.reason.view()))) {
    log_.line(LogEvent::Level::kWarning, "reply to command %llu lost: reply queue full",
              static_cast<unsigned long long>(command.command_id));
  }
  if (outcome.accepted) {
    log_.line(LogEvent::Level::kInfo, "command %llu from '%s' (%s) accepted",
              static_cast<unsigned long long>(command.command_id), command.sender.data, dds::to_string(command.kind));
  } else {
    alarms_.raise(dds::AlarmSeverity::kWarning, alarm_code::kCommandRejected, "command", outcome.field.data,
                  "command %llu from '%s' (%s) rejected: %s: %s", static_cast<unsigned long long>(command.command_id),
                  command.sender.data, dds::to_string(command.kind), outcome.field.data, outcome.reason.data);
    return;
  }
  if (outcome.clear_jam) {
    jam_.operator_clear();
    jam_out_ = control::JamOutputs{};
    alarms_.clear(alarm_code::kJamLockedOut, "screw");
  }
  if (outcome.restart_drives) {
    bool reboot = false;
    for (LoopDrive* drive : {&screw_, &traverse_}) {
      if (drive->operational()) continue;
      boot_again(*drive, now, canopen::NmtCommand::kResetCommunication);
      reboot = true;
    }
    screw_.fault_reset();
    traverse_.fault_reset();
    screw_.enable();
    traverse_.enable();
    drives_disabled_ = false;
    enter(reboot ? Lifecycle::kBooting : Lifecycle::kEnabling);
  }
  if (outcome.ack_alarm) {
    alarms_.acknowledge(outcome.ack_code);
  }
  if (outcome.dump) request_recording(recorder::DumpCause::kOperator);
  if (outcome.nmt_reset) reset_node(static_cast<canopen::NodeId>(outcome.sdo_request.node), now);
  if (settings_.powder_index != powder_before || settings_.gap_mm != gap_before) {
    parameters_.powder_index = settings_.powder_index;
    parameters_.gap_mm = settings_.gap_mm;
    model_ = parameters_.model();
    log_.line(LogEvent::Level::kInfo, "now powder %s, gap %.3f mm", parameters_.powder().name.data, settings_.gap_mm);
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
  recorder::ParametersEvent event;
  event.version = next.version;
  event.powder_name = next.powder().name;
  event.gap_mm = next.gap_mm;
  event.model_version = model_version_;
  log_event(event);
  log_.line(LogEvent::Level::kInfo, "parameters version %u in use (powder %s, gap %.3f mm), model version %u",
            next.version, next.powder().name.data, next.gap_mm, model_version_);
}

void FeederLoop::take_calibration(const ModelCalibration& next) {
  calibration_ = next;
  apply_calibration();
  ++model_version_;
  recorder::CalibrationEvent event;
  event.version = next.version;
  event.powder_name = next.powder_name;
  event.phi_gap = next.mfr.phi_gap;
  event.phi_screw_eta = next.mfr.phi_screw_eta;
  event.model_version = model_version_;
  log_event(event);
  log_.line(LogEvent::Level::kInfo,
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

}  // namespace afsd::daemon
