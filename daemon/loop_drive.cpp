#include "daemon/loop_drive.hpp"

#include "daemon/feeder_loop.hpp"

namespace afsd::daemon {

namespace {

const char* role_name(dds::DriveRole role) { return role == dds::DriveRole::kScrew ? "screw" : "traverse"; }

}  // namespace

void LoopDrive::on_boot(const canopen::BootResult& result) noexcept {
  restart_intake();
  boot_done_ = true;
  boot_ok_ = result.ok();
  operational_ = result.ok();
  loop_.drive_booted(*this, result);
}

void LoopDrive::on_nmt_state(canopen::NmtState state) noexcept {
  if (!operational_ || state == canopen::NmtState::kOperational) return;
  operational_ = false;  // the master un-booted it: no PDOs until it is booted again
  loop_.drive_left_operational(*this, state);
}

void LoopDrive::on_heartbeat_lost(canopen::TimePoint last_seen, canopen::TimePoint now) noexcept {
  heartbeat_lost_ = true;
  loop_.drive_heartbeat(*this, true, std::chrono::duration<double, std::milli>(now - last_seen).count());
}

void LoopDrive::on_heartbeat_regained(canopen::TimePoint) noexcept {
  heartbeat_lost_ = false;
  loop_.drive_heartbeat(*this, false, 0.0);
}

void LoopDrive::on_emcy(const canopen::Emcy& emcy, canopen::TimePoint now) noexcept {
  if (!canopen::emcy_well_formed(emcy) || !asda_a2::sends_emcy_code(emcy.code)) {
    ++emcy_junk_;
    return;
  }
  if (now - emcy_window_start_ >= std::chrono::seconds(1)) {
    emcy_window_start_ = now;
    emcy_in_window_ = 0;
  }
  if (++emcy_in_window_ > profile().plausibility.emcy_max_per_s) {
    ++emcy_junk_;  // a real drive raises an error once, not in a stream
    return;
  }
  loop_.drive_emcy(*this, emcy);
}

void LoopDrive::on_bus_state(can::BusState previous, can::BusState current) noexcept {
  // Every driver hears the bus state; the screw drive speaks for the bus.
  if (role_ == dds::DriveRole::kScrew) loop_.bus_state_changed(previous, current);
}

void LoopDrive::on_sdo_result(const canopen::SdoResult& result) noexcept { loop_.drive_sdo_result(*this, result); }

void LoopDrive::on_state_change(ds402::State previous, ds402::State current, canopen::TimePoint) noexcept {
  loop_.drive_state_changed(*this, previous, current);
}

void LoopDrive::on_error_code(std::uint16_t, std::uint16_t current, canopen::TimePoint) noexcept {
  loop_.drive_error_code(*this, current);
}

// ---- what each event means to the loop (loop thread, inside poll()) ------------------------

void FeederLoop::drive_booted(LoopDrive& drive, const canopen::BootResult& result) noexcept {
  const canopen::NodeIdentity& id = result.identity;
  // Whatever answered the identity read, also when it is not the drive expected.
  if (result.status != canopen::BootStatus::kNoBootUp && result.status != canopen::BootStatus::kIdentityUnreadable) {
    publish_identity(drive, id);
  }
  if (result.ok()) {
    log_.line(LogEvent::Level::kInfo,
              "%s drive (node %u) booted after %d attempt(s): vendor 0x%08X, product 0x%08X, revision 0x%08X, serial "
              "%u, '%s'",
              role_name(drive.role()), drive.node_id(), result.attempts, id.vendor_id, id.product_code, id.revision,
              id.serial_number, id.device_name.data());
    return;
  }
  failure_.set(canopen::to_string(result.status));
  if (result.status == canopen::BootStatus::kIdentityMismatch) {
    // The alarm fits its 192 characters; the whole identity found goes to the log.
    alarms_.raise(dds::AlarmSeverity::kCritical, alarm_code::kIdentityMismatch, role_name(drive.role()), "",
                  "node %u is not the %s drive: %s expected 0x%08X, found 0x%08X (vendor 0x%08X, product 0x%08X, "
                  "serial %u); drives not enabled",
                  drive.node_id(), role_name(drive.role()), canopen::identity_field_name(result.sub), result.written,
                  result.read_back, id.vendor_id, id.product_code, id.serial_number);
    log_.line(LogEvent::Level::kError,
              "node %u answers vendor 0x%08X, product 0x%08X, revision 0x%08X, serial %u, '%s'", drive.node_id(),
              id.vendor_id, id.product_code, id.revision, id.serial_number, id.device_name.data());
    return;
  }
  alarms_.raise(dds::AlarmSeverity::kCritical, alarm_code::kBootFailed, role_name(drive.role()), "",
                "%s drive (node %u) did not boot: %s (object 0x%04X:%u, abort 0x%08X, wrote 0x%X, read back 0x%X, %d "
                "attempts)",
                role_name(drive.role()), drive.node_id(), canopen::to_string(result.status), result.index, result.sub,
                result.abort_code, result.written, result.read_back, result.attempts);
}

void FeederLoop::drive_left_operational(LoopDrive& drive, canopen::NmtState state) noexcept {
  alarms_.raise(
      dds::AlarmSeverity::kCritical, alarm_code::kDriveNotOperational, role_name(drive.role()), "",
      "%s drive (node %u) left NMT operational for %s: it takes no targets until booted again (enable boots it)",
      role_name(drive.role()), drive.node_id(), canopen::to_string(state));
}

void FeederLoop::drive_heartbeat(LoopDrive& drive, bool lost, double silent_ms) noexcept {
  if (lost) {
    alarms_.raise(dds::AlarmSeverity::kCritical, alarm_code::kHeartbeatLost, role_name(drive.role()), "",
                  "lost heartbeat of the %s drive (node %u): none for %.1f ms", role_name(drive.role()),
                  drive.node_id(), silent_ms);
  } else {
    alarms_.clear(alarm_code::kHeartbeatLost, role_name(drive.role()));
    alarms_.raise(dds::AlarmSeverity::kInfo, alarm_code::kHeartbeatRegained, role_name(drive.role()), "",
                  "heartbeat of the %s drive (node %u) is back", role_name(drive.role()), drive.node_id());
  }
}

void FeederLoop::drive_emcy(LoopDrive& drive, const canopen::Emcy& emcy) noexcept {
  if (emcy.code == 0) {
    alarms_.clear(alarm_code::kDriveEmcy, role_name(drive.role()));
    return;
  }
  const asda_a2::Alarm* alarm = asda_a2::find_alarm(emcy.code);
  alarms_.raise(alarm != nullptr && alarm->jam_signature ? dds::AlarmSeverity::kWarning : dds::AlarmSeverity::kError,
                emcy.code, role_name(drive.role()), "", "EMCY 0x%04X from the %s drive: %s %s", emcy.code,
                role_name(drive.role()), alarm != nullptr ? alarm->id : "",
                alarm != nullptr ? alarm->name : canopen::emcy_class_text(emcy.code));
}

void FeederLoop::drive_state_changed(LoopDrive& drive, ds402::State previous, ds402::State current) noexcept {
  if (current == ds402::State::kFault) request_recording(recorder::DumpCause::kFault);
  log_.line(LogEvent::Level::kInfo, "%s drive: %s -> %s", role_name(drive.role()), ds402::to_string(previous),
            ds402::to_string(current));
}

void FeederLoop::drive_error_code(LoopDrive& drive, std::uint16_t current) noexcept {
  if (current == 0) return;
  const asda_a2::Alarm* alarm = asda_a2::find_alarm(current);
  log_.line(LogEvent::Level::kWarning, "%s drive error code 0x%04X %s", role_name(drive.role()), current,
            alarm != nullptr ? alarm->name : "(not in the ASD-A2 table)");
}

void FeederLoop::bus_state_changed(can::BusState previous, can::BusState current) noexcept {
  bus_state_ = current;
  alarms_.raise(bus_usable(current) ? dds::AlarmSeverity::kWarning : dds::AlarmSeverity::kCritical,
                alarm_code::kBusState, "can", "", "CAN bus %s -> %s", can::to_string(previous),
                can::to_string(current));
}

}  // namespace afsd::daemon
