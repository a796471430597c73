#include "daemon/control/jam_supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace afsd::control {

const char* to_string(JamPhase phase) {
  switch (phase) {
    case JamPhase::kMonitoring: return "monitoring";
    case JamPhase::kStopping: return "stopping";
    case JamPhase::kReversing: return "reversing";
    case JamPhase::kForwarding: return "forwarding";
    case JamPhase::kLockedOut: return "locked_out";
  }
  return "unknown";
}

JamOutputs JamSupervisor::output(JamEvent event) const {
  JamOutputs out;
  out.phase = phase_;
  out.event = event;
  out.tries = tries_;
  out.cause = cause_;
  out.omega_cap_rpm = omega_cap_rpm_;
  switch (phase_) {
    case JamPhase::kMonitoring: break;
    case JamPhase::kStopping: out.screw_owned = true; break;
    case JamPhase::kReversing:
      out.screw_owned = true;
      out.screw_omega_rpm = -parameters_.reverse_rpm;
      break;
    case JamPhase::kForwarding:
      out.screw_owned = true;
      out.screw_omega_rpm = parameters_.forward_rpm;
      break;
    case JamPhase::kLockedOut: out.safe_stop = true; break;
  }
  return out;
}

void JamSupervisor::declare_jam(const JamInputs& in, const char* cause) {
  cause_ = cause;
  ++tries_;
  // The speed to resume from is the one the screw fed at when it jammed. A jam found while clearing
  // (the clearing speed is no feeding speed), or with the screw standing still (an overload at
  // standstill), keeps the one before: a share of 0 rpm would cap feeding at 0 rpm for good.
  const double speed_rpm = std::max(in.omega_cmd_rpm, std::abs(in.screw_omega_rpm));
  if (phase_ == JamPhase::kMonitoring && speed_rpm >= parameters_.stopped_omega_rpm) omega_at_jam_rpm_ = speed_rpm;
  phase_ = tries_ > parameters_.max_tries ? JamPhase::kLockedOut : JamPhase::kStopping;
  phase_time_s_ = 0.0;
  above_limit_s_ = 0.0;
  rising_s_ = 0.0;
  history_count_ = 0;
}

JamOutputs JamSupervisor::lock_out(const char* cause) {
  phase_ = JamPhase::kLockedOut;
  cause_ = cause;
  return output(JamEvent::kLockedOut);
}

JamOutputs JamSupervisor::interrupt(const char* cause) {
  return clearing() ? lock_out(cause) : output(JamEvent::kNone);
}

void JamSupervisor::operator_clear() {
  const bool was_locked = phase_ == JamPhase::kLockedOut;
  phase_ = JamPhase::kMonitoring;
  tries_ = 0;
  omega_cap_rpm_ = 1e300;
  omega_at_jam_rpm_ = 0.0;
  phase_time_s_ = 0.0;
  above_limit_s_ = 0.0;
  rising_s_ = 0.0;
  history_count_ = 0;
  if (was_locked) cause_ = "";
}

JamOutputs JamSupervisor::update(const JamInputs& in, double dt_s) {
  time_s_ += dt_s;
  phase_time_s_ += dt_s;
  const double degrees_per_s = std::abs(in.screw_omega_rpm) * 6.0;  // 1 rpm = 6 deg/s
  const bool overload_raised = in.overload_alarm && !overload_before_;
  overload_before_ = in.overload_alarm;

  // While clearing, only the jam's own trip, the overload, is reset and cleared again; any other fault
  // (overcurrent, encoder, a lost master) is no jam, and resetting it would turn a screw the drive stopped
  // for a reason of its own: a lock-out, while the loop safe-stops on the fault.
  if (clearing() && in.drive_faulted && !in.overload_alarm)
    return lock_out("drive fault other than overload while clearing");

  switch (phase_) {
    case JamPhase::kMonitoring: {
      // Torque history for the slope: a fixed ring, oldest sample within the window is the base.
      torque_history_[history_head_] = in.screw_torque_percent;
      time_history_[history_head_] = time_s_;
      history_head_ = (history_head_ + 1) % kHistory;
      history_count_ = std::min(history_count_ + 1, kHistory);
      // Walk back from the newest sample to the oldest one still inside the window.
      double slope_percent_s = 0.0;
      const double window_s = parameters_.slope_window_ms / 1000.0;
      for (std::size_t back = 2; back <= history_count_; ++back) {
        const std::size_t idx = (history_head_ + kHistory - back) % kHistory;
        const double age_s = time_s_ - time_history_[idx];
        if (age_s > window_s + 1e-12) break;
        if (age_s > 0.0) slope_percent_s = (in.screw_torque_percent - torque_history_[idx]) / age_s;
      }
      // The level, like the slope, only while the screw is asked to turn: torque at standstill (a
      // screw held in packed powder) is no jam of a turning screw, and declared one it would clear a
      // screw the operator has stopped (bench/soak.sh: detected at 0 rpm, resumed at most 0 rpm).
      above_limit_s_ =
          in.feeding && in.screw_torque_percent > parameters_.torque_limit_percent ? above_limit_s_ + dt_s : 0.0;
      // The slope, like the level, must hold for torque_hold_ms: a jam is consistent evidence, not
      // one fast step (a transient of the plant, a late or corrupted sample).
      const bool rising = in.feeding && slope_percent_s > parameters_.torque_slope_percent_s &&
                          in.screw_torque_percent > 0.5 * parameters_.torque_limit_percent;
      rising_s_ = rising ? rising_s_ + dt_s : 0.0;

      if (in.feeding) {
        feeding_clean_s_ += dt_s;
        if (feeding_clean_s_ >= parameters_.clean_interval_s) tries_ = 0;
      }
      const char* cause = nullptr;
      // An overload already acted on, still named by a drive left in Fault (a lock-out the operator
      // has cleared): reset the drive; the overload counts again once the reset has cleared it.
      const bool reset_known_overload = in.overload_alarm && !overload_raised && in.drive_faulted;
      if (overload_raised) {
        cause = "drive overload alarm";
      } else if (above_limit_s_ * 1000.0 >= parameters_.torque_hold_ms) {
        cause = "torque above limit";
      } else if (rising_s_ * 1000.0 >= parameters_.torque_hold_ms) {
        cause = "torque rising too fast";
      }
      if (cause == nullptr) {
        JamOutputs out = output(JamEvent::kNone);
        out.request_fault_reset = reset_known_overload;
        return out;
      }
      feeding_clean_s_ = 0.0;
      declare_jam(in, cause);
      return output(phase_ == JamPhase::kLockedOut ? JamEvent::kLockedOut : JamEvent::kDetected);
    }
    case JamPhase::kStopping: {
      JamOutputs out = output(JamEvent::kNone);
      out.request_fault_reset = in.drive_faulted;  // the overload the jam tripped
      if (!in.drive_faulted && std::abs(in.screw_omega_rpm) < parameters_.stopped_omega_rpm) {
        phase_ = JamPhase::kReversing;
        phase_time_s_ = 0.0;
        angle_deg_ = 0.0;
      } else if (phase_time_s_ * 1000.0 > parameters_.stop_timeout_ms) {
        return lock_out("screw did not stop after a jam");
      }
      return out;
    }
    case JamPhase::kReversing:
    case JamPhase::kForwarding: {
      if (in.drive_faulted) {
        // Overloaded again while clearing: back to stopping (counts as a further try).
        declare_jam(in, "drive overload during clearing");
        return output(phase_ == JamPhase::kLockedOut ? JamEvent::kLockedOut : JamEvent::kDetected);
      }
      // Angle from the measured speed in the commanded direction only.
      const bool reversing = phase_ == JamPhase::kReversing;
      if ((reversing && in.screw_omega_rpm < 0.0) || (!reversing && in.screw_omega_rpm > 0.0)) {
        angle_deg_ += degrees_per_s * dt_s;
      }
      const double target_deg = reversing ? parameters_.reverse_angle_deg : parameters_.forward_angle_deg;
      // A screw that cannot make the angle in four times the nominal time is still jammed.
      const double nominal_s = target_deg / (6.0 * (reversing ? parameters_.reverse_rpm : parameters_.forward_rpm));
      if (angle_deg_ >= target_deg) {
        if (reversing) {
          phase_ = JamPhase::kForwarding;
          phase_time_s_ = 0.0;
          angle_deg_ = 0.0;
          return output(JamEvent::kNone);
        }
        phase_ = JamPhase::kMonitoring;
        // No feeding speed known yet (the first jam came at standstill): no cap to set.
        if (omega_at_jam_rpm_ > 0.0) omega_cap_rpm_ = parameters_.resume_factor * omega_at_jam_rpm_;
        feeding_clean_s_ = 0.0;
        history_count_ = 0;
        return output(JamEvent::kCleared);
      }
      if (phase_time_s_ > 4.0 * nominal_s + 1.0) {
        declare_jam(in, "clearing manoeuvre did not turn the screw");
        return output(phase_ == JamPhase::kLockedOut ? JamEvent::kLockedOut : JamEvent::kDetected);
      }
      return output(JamEvent::kNone);
    }
    case JamPhase::kLockedOut: return output(JamEvent::kNone);
  }
  return output(JamEvent::kNone);
}

}  // namespace afsd::control
