// FeederLoop, its lifecycle and faults: what moves the loop between booting, enabling, running, safe
// stop, stopping, stopped and failed (docs/architecture.md, the loop's lifecycle), what counts as a
// fault, and the junk on the bus that is counted before it is a fault. The cycle is in feeder_loop.cpp.
#include <cmath>

#include "daemon/feeder_loop.hpp"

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

dds::Lifecycle wire_lifecycle(Lifecycle lifecycle) noexcept {
  switch (lifecycle) {
    case Lifecycle::kBooting: return dds::Lifecycle::kBooting;
    case Lifecycle::kEnabling: return dds::Lifecycle::kEnabling;
    case Lifecycle::kRunning: return dds::Lifecycle::kRunning;
    case Lifecycle::kSafeStop: return dds::Lifecycle::kSafeStop;
    case Lifecycle::kStopping: return dds::Lifecycle::kStopping;
    case Lifecycle::kStopped: return dds::Lifecycle::kStopped;
    case Lifecycle::kFailed: return dds::Lifecycle::kFailed;
  }
  return dds::Lifecycle::kFailed;
}

namespace {

// Below this the traverse counts as standing (with the screw below limits.stopped_omega_rpm).
constexpr double kStoppedTraverseMmS = 0.01;
// Stopping: once disabled, the drives have this long to report it before the loop ends anyway.
constexpr double kDisableReportTimeoutS = 1.0;
// No junk for this long ends a burst: its warning is cleared and the next junk is a new burst.
constexpr double kJunkBurstQuietS = 5.0;

}  // namespace

const LoopDrive* FeederLoop::bus_integrity_lost() const {
  for (const LoopDrive* drive : {&screw_, &traverse_}) {
    if (static_cast<long>(drive->intake().implausible_in_a_row) >= options_.implausible_in_a_row_max) return drive;
  }
  return nullptr;
}

BusJunk FeederLoop::bus_junk() const {
  BusJunk junk;
  junk.emcy_junk = master_.statistics().malformed_emcy;
  for (const LoopDrive* drive : {&screw_, &traverse_}) {
    junk.pdo_length_errors += drive->intake().length_errors;
    junk.implausible_samples += drive->intake().implausible;
    junk.emcy_junk += drive->emcy_junk();
  }
  return junk;
}

void FeederLoop::watch_bus_junk(double dt_s) {
  const BusJunk junk = bus_junk();
  if (junk.total() != junk_seen_.total()) {
    if (!junk_warning_active_) {
      alarms_.raise(dds::AlarmSeverity::kWarning, alarm_code::kBusJunk, "can", "",
                    "junk on the CAN bus dropped: %llu PDOs of wrong length, %llu implausible samples, %llu EMCYs "
                    "(totals on afsd/loop_health)",
                    static_cast<unsigned long long>(junk.pdo_length_errors),
                    static_cast<unsigned long long>(junk.implausible_samples),
                    static_cast<unsigned long long>(junk.emcy_junk));
      junk_warning_active_ = true;
    }
    junk_seen_ = junk;
    junk_quiet_s_ = 0.0;
    return;
  }
  if (!junk_warning_active_) return;
  junk_quiet_s_ += dt_s;
  if (junk_quiet_s_ < kJunkBurstQuietS) return;
  junk_warning_active_ = false;
  alarms_.clear(alarm_code::kBusJunk, "can");
  log_.line(LogEvent::Level::kInfo,
            "no junk on the CAN bus for %.0f s; dropped so far: %llu PDOs of wrong length, %llu implausible "
            "samples, %llu EMCYs",
            kJunkBurstQuietS, static_cast<unsigned long long>(junk.pdo_length_errors),
            static_cast<unsigned long long>(junk.implausible_samples), static_cast<unsigned long long>(junk.emcy_junk));
}

bool FeederLoop::link_fault_present() const {
  return !screw_.heartbeat_ok() || !traverse_.heartbeat_ok() || !bus_usable(bus_state_) ||
         bus_integrity_lost() != nullptr;
}

bool FeederLoop::fault_present() const {
  // An overload is the jam supervisor's to reset, in any phase; every other fault of the screw is a safe stop, also
  // in the middle of a clearing manoeuvre.
  const bool screw_fault = screw_.state() == ds402::State::kFault && !screw_.overloaded();
  return link_fault_present() || screw_fault || traverse_.state() == ds402::State::kFault;
}

void FeederLoop::enter_safe_stop(const char* why) {
  if (lifecycle_ == Lifecycle::kSafeStop) return;
  enter(Lifecycle::kSafeStop, why);
  request_recording(recorder::DumpCause::kSafeStop);
  drives_disabled_ = false;
  settings_.request.enabled = false;
  failure_.set(why);
  alarms_.raise(dds::AlarmSeverity::kCritical, alarm_code::kDriveFault, "daemon", "", "safe stop: %s", why);
  // A clearing manoeuvre cut short has not cleared the jam: the next enable must not resume it.
  const control::JamOutputs jam = jam_.interrupt("clearing interrupted by a safe stop");
  if (jam.event == control::JamEvent::kLockedOut) {
    jam_out_ = jam;
    alarms_.raise(dds::AlarmSeverity::kCritical, alarm_code::kJamLockedOut, "screw", "",
                  "jam clearing interrupted by the safe stop (%s): waiting for the operator's clear-jam", why);
  }
}

bool FeederLoop::disable_drives_once_stopped(bool stopped) {
  if (drives_disabled_ || !(stopped || lifecycle_time_s_ > options_.stop_timeout_s)) return false;
  screw_.disable();
  traverse_.disable();
  drives_disabled_ = true;
  return true;
}

void FeederLoop::enter(Lifecycle next, const char* why) {
  if (next == lifecycle_) return;
  recorder::LifecycleEvent event;
  event.from = to_string(lifecycle_);
  event.to = to_string(next);
  event.reason.set(why);
  log_event(event);
  lifecycle_ = next;
  lifecycle_time_s_ = 0.0;
}

bool FeederLoop::axes_standing() const noexcept {
  return std::abs(plant_.omega_rpm) < parameters_.limits.stopped_omega_rpm &&
         std::abs(plant_.u_mm_s) < kStoppedTraverseMmS && setpoint_.u_cmd_mm_s == 0.0;
}

void FeederLoop::advance_lifecycle() {
  const bool stopped = axes_standing();
  switch (lifecycle_) {
    case Lifecycle::kBooting:
      if (screw_.boot_done() && traverse_.boot_done()) {
        if (screw_.boot_ok() && traverse_.boot_ok()) {
          screw_.enable();
          traverse_.enable();
          enter(Lifecycle::kEnabling);
          log_.line(LogEvent::Level::kInfo, "both drives booted; enabling (CiA 402 to Operation Enabled)");
        } else {
          enter(Lifecycle::kFailed);
        }
      }
      break;
    case Lifecycle::kEnabling:
      if (screw_.state() == ds402::State::kOperationEnabled && traverse_.state() == ds402::State::kOperationEnabled) {
        enter(Lifecycle::kRunning);
        failure_.set("");
        ready_.store(true, std::memory_order_release);
        log_.line(LogEvent::Level::kInfo, "drives in Operation Enabled: the loop is in control");
      } else if (lifecycle_time_s_ > options_.enable_timeout_s) {
        if (ready_.load()) {
          enter_safe_stop("the drives did not reach Operation Enabled after a restart");
        } else {
          failure_.set("the drives did not reach Operation Enabled in time");
          enter(Lifecycle::kFailed);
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
      else if (const LoopDrive* drive = bus_integrity_lost()) {
        alarms_.raise(dds::AlarmSeverity::kCritical, alarm_code::kBusIntegrity,
                      drive->role() == dds::DriveRole::kScrew ? "screw" : "traverse", "",
                      "bus integrity: %u implausible samples in a row from the %s drive (node %u, limit %ld): "
                      "its feedback cannot be believed",
                      drive->intake().implausible_in_a_row,
                      drive->role() == dds::DriveRole::kScrew ? "screw" : "traverse", drive->node_id(),
                      options_.implausible_in_a_row_max);
        enter_safe_stop("bus integrity lost: implausible samples in a row");
      } else if (screw_.state() == ds402::State::kFault) enter_safe_stop("screw drive fault");
      else enter_safe_stop("traverse drive fault");
      break;
    }
    case Lifecycle::kSafeStop:
      // Screw first (the policy holds U while the screw turns), then both drives disabled.
      disable_drives_once_stopped(stopped);
      break;
    case Lifecycle::kStopping:
      if (disable_drives_once_stopped(stopped)) {
        lifecycle_time_s_ = 0.0;  // no change of state: the drives' time to report disabled starts now
      } else if (drives_disabled_) {
        const bool screw_off = screw_.state() != ds402::State::kOperationEnabled || !screw_.in_contact();
        const bool traverse_off = traverse_.state() != ds402::State::kOperationEnabled || !traverse_.in_contact();
        if ((screw_off && traverse_off) || lifecycle_time_s_ > kDisableReportTimeoutS) enter(Lifecycle::kStopped);
      }
      break;
    case Lifecycle::kStopped:
    case Lifecycle::kFailed: break;
  }
}

}  // namespace afsd::daemon
