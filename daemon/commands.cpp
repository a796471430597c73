#include "daemon/commands.hpp"

#include <cmath>

namespace afsd::daemon {

namespace {

CommandOutcome reject(const char* field, const char* format, double a = 0.0, double b = 0.0, double c = 0.0) {
  CommandOutcome out;
  out.field.set(field);
  out.reason.format(format, a, b, c);
  return out;
}

CommandOutcome accept() {
  CommandOutcome out;
  out.accepted = true;
  return out;
}

bool in_range(double v, double min, double max) { return std::isfinite(v) && v >= min && v <= max; }

// The checks SDO and NMT commands share: a drive of this daemon, booted; writes and resets only while
// the feeder is disabled and both axes stand. Empty outcome field: passed.
CommandOutcome check_commissioning(const dds::CommandSample& command, const CommandContext& context,
                                   const OperatorSettings& settings, bool changes_the_drive) {
  CommandOutcome out;
  if (command.node_id == 0 || (command.node_id != context.screw_node && command.node_id != context.traverse_node)) {
    out.field.set("node_id");
    out.reason.format("node %u is not a drive of this daemon; allowed %u (screw) or %u (traverse)", command.node_id,
                      context.screw_node, context.traverse_node);
    return out;
  }
  if (!context.drives_booted) {
    out.field.set("kind");
    out.reason.set("the master is booting the drives: wait until it is done (afsd-monitor shows the lifecycle)");
    return out;
  }
  if (changes_the_drive && (settings.request.enabled || !context.axes_standing)) {
    out.field.set("kind");
    out.reason.set(settings.request.enabled
                       ? "the feeder is enabled: disable it (afsd-cmd disable) before writing to or resetting a drive"
                       : "an axis still moves: wait until both stand before writing to or resetting a drive");
  }
  return out;
}

}  // namespace

CommandOutcome apply_command(const dds::CommandSample& command, const LoopParameters& parameters,
                             const CommandContext& context, OperatorSettings& settings) {
  if (!dds::is_known(command.kind)) return reject("kind", "unknown command kind %.0f", double(command.kind));

  switch (command.kind) {
    case dds::CommandKind::kEnable: {
      if (context.jam_locked_out) {
        return reject("kind", "jam lock-out after repeated jams: clear the jam (clear-jam) before enabling");
      }
      if (context.safe_stopped && context.fault_present) {
        return reject("kind", "safe stop: the fault (lost heartbeat, CAN bus off or down) is still present");
      }
      if (!context.running && !context.safe_stopped) return reject("kind", "the drives are not ready yet");
      CommandOutcome out = accept();
      out.restart_drives = context.safe_stopped;
      settings.request.enabled = true;
      return out;
    }
    case dds::CommandKind::kDisable: settings.request.enabled = false; return accept();

    case dds::CommandKind::kSet: {
      if (!dds::is_known(command.target_mode)) return reject("target_mode", "unknown target mode");
      if (command.target_mode == dds::TargetMode::kNone && !command.u_target_given) {
        return reject("target_mode", "nothing to set: give omega_target_rpm, mfr_target_g_s or u_target_mm_s");
      }
      const double omega_max = parameters.limits.omega_max_rpm;
      if (command.target_mode == dds::TargetMode::kOmega && !in_range(command.omega_target_rpm, 0.0, omega_max)) {
        return reject("omega_target_rpm",
                      "%g rpm is out of range; allowed 0 <= value <= %g rpm (control.omega_max_rpm)",
                      command.omega_target_rpm, omega_max);
      }
      if (command.target_mode == dds::TargetMode::kMfr &&
          !in_range(command.mfr_target_g_s, 0.0, parameters.mfr_max_g_s)) {
        return reject("mfr_target_g_s", "%g g/s is out of range; allowed 0 <= value <= %g g/s", command.mfr_target_g_s,
                      parameters.mfr_max_g_s);
      }
      if (command.u_target_given && !in_range(command.u_target_mm_s, 0.0, parameters.limits.u_max_mm_s)) {
        return reject("u_target_mm_s", "%g mm/s is out of range; allowed 0 <= value <= %g mm/s (control.u_max_mm_s)",
                      command.u_target_mm_s, parameters.limits.u_max_mm_s);
      }
      if (command.target_mode == dds::TargetMode::kOmega) {
        settings.request.mfr_mode = false;
        settings.request.omega_rpm = command.omega_target_rpm;
      } else if (command.target_mode == dds::TargetMode::kMfr) {
        settings.request.mfr_mode = true;
        settings.request.mfr_g_s = command.mfr_target_g_s;
      }
      if (command.u_target_given) settings.request.u_mm_s = command.u_target_mm_s;
      return accept();
    }
    case dds::CommandKind::kSetGap: {
      const double d_p = parameters.powders[settings.powder_index].physics.particle_size_mm;
      if (!in_range(command.gap_mm, 0.0, 50.0) || command.gap_mm <= d_p) {
        return reject("gap_mm", "%g mm is out of range; allowed %g < value <= 50 mm (above the particle size d50)",
                      command.gap_mm, d_p);
      }
      if (settings.request.enabled) {
        return reject("gap_mm", "the gap is set by hand on the lift: disable feeding before telling a new gap");
      }
      settings.gap_mm = command.gap_mm;
      return accept();
    }
    case dds::CommandKind::kSetPowder: {
      const std::size_t index = parameters.find_powder(command.powder_name.view());
      if (index >= parameters.powder_count) {
        CommandOutcome out = reject("powder_name", "");
        out.reason.format("no powder '%s' in the config's powders/ folder", command.powder_name.data);
        return out;
      }
      if (settings.request.enabled) return reject("powder_name", "disable feeding before changing the powder");
      const double d_p = parameters.powders[index].physics.particle_size_mm;
      if (settings.gap_mm <= d_p) {
        return reject("powder_name", "the present gap %g mm does not pass this powder's d50 %g mm", settings.gap_mm,
                      d_p);
      }
      settings.powder_index = index;
      return accept();
    }
    case dds::CommandKind::kClearJam: {
      CommandOutcome out = accept();
      out.clear_jam = true;
      return out;
    }
    case dds::CommandKind::kAckAlarm: {
      CommandOutcome out = accept();
      out.ack_alarm = true;
      out.ack_code = command.alarm_code;
      return out;
    }
    case dds::CommandKind::kSdoRead:
    case dds::CommandKind::kSdoWrite: {
      const bool write = command.kind == dds::CommandKind::kSdoWrite;
      CommandOutcome out = check_commissioning(command, context, settings, write);
      if (out.field.data[0] != '\0') return out;
      if (command.sdo_index == 0) return reject("sdo_index", "0x0000 is not an object; allowed 0x0001 .. 0xFFFF");
      if (!dds::is_known(command.sdo_type) || (write && command.sdo_type == dds::SdoType::kNone)) {
        return reject("sdo_type", "unknown data type; allowed u8, u16, u32, i8, i16, i32");
      }
      if (write &&
          (command.sdo_value < dds::sdo_min(command.sdo_type) || command.sdo_value > dds::sdo_max(command.sdo_type))) {
        out.field.set("sdo_value");
        out.reason.format("%lld is out of range for %s; allowed %lld <= value <= %lld",
                          static_cast<long long>(command.sdo_value), dds::to_string(command.sdo_type),
                          static_cast<long long>(dds::sdo_min(command.sdo_type)),
                          static_cast<long long>(dds::sdo_max(command.sdo_type)));
        return out;
      }
      out.accepted = true;
      out.sdo = true;
      out.sdo_request.node = command.node_id;
      out.sdo_request.index = command.sdo_index;
      out.sdo_request.sub = command.sdo_sub;
      out.sdo_request.upload = !write;
      out.sdo_request.value = static_cast<std::uint32_t>(command.sdo_value);  // two's complement for the signed
      out.sdo_request.size = dds::sdo_size(command.sdo_type);
      return out;
    }
    case dds::CommandKind::kNmtReset: {
      CommandOutcome out = check_commissioning(command, context, settings, true);
      if (out.field.data[0] != '\0') return out;
      out.accepted = true;
      out.nmt_reset = true;
      out.sdo_request.node = command.node_id;
      return out;
    }
    case dds::CommandKind::kDump: {  // in every state: a recording is most wanted when things went wrong
      CommandOutcome out = accept();
      out.dump = true;
      return out;
    }
  }
  return reject("kind", "unknown command kind");
}

}  // namespace afsd::daemon
