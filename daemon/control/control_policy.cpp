#include "daemon/control/control_policy.hpp"

#include <algorithm>
#include <cmath>

namespace afsd::control {

const char* to_string(ClampReason reason) {
  switch (reason) {
    case ClampReason::kNone: return "none";
    case ClampReason::kJamMargin: return "jam_margin";
    case ClampReason::kMaxSpeed: return "max_speed";
    case ClampReason::kRateLimit: return "rate_limit";
    case ClampReason::kFault: return "fault";
    case ClampReason::kDisabled: return "disabled";
    case ClampReason::kSequencing: return "sequencing";
    case ClampReason::kJamClearing: return "jam_clearing";
    case ClampReason::kJamResumeCap: return "jam_resume_cap";
    case ClampReason::kUnreachable: return "unreachable";
  }
  return "unknown";
}

Setpoint ControlPolicy::update(const feeder::FeederModel& model, double gap_mm, const OperatorRequest& request,
                               const PlantState& plant, const Override& override_, double dt_s) {
  Setpoint sp;
  const bool feeding = request.enabled && !override_.safe_stop;
  const double keep = 1.0 - limits_.jam_margin_fraction;

  // Traverse: the asked U, but never below the U that the screw's present speed needs to stay inside
  // the margin (omega_jam is linear in U), and never above the last command while holding.
  sp.u_asked_mm_s = feeding ? std::clamp(request.u_mm_s, 0.0, limits_.u_max_mm_s) : 0.0;
  const double omega_jam_per_u = model.omega_jam_rpm(1.0, gap_mm);
  const double screw_rpm = std::max(std::abs(plant.omega_rpm), override_.screw_owned ? 1.0 : 0.0);
  const bool screw_turning = std::abs(plant.omega_rpm) > limits_.stopped_omega_rpm || override_.screw_owned;
  double u_needed = 0.0;
  if (screw_turning) {
    u_needed = omega_jam_per_u > 0.0 ? screw_rpm / (keep * omega_jam_per_u) : u_cmd_mm_s_;
  }
  sp.u_cmd_mm_s = std::max(sp.u_asked_mm_s, std::min(u_needed, u_cmd_mm_s_));
  const bool holding_u = sp.u_cmd_mm_s > sp.u_asked_mm_s;

  // Jam limit for the smaller of measured and asked U: a U drop from either side pulls omega down in
  // this cycle, while the traverse itself is held until the screw has slowed.
  sp.u_limit_mm_s = std::min(plant.u_mm_s, sp.u_asked_mm_s);
  sp.omega_limit_rpm = keep * model.omega_jam_rpm(sp.u_limit_mm_s, gap_mm);

  ClampReason reason = ClampReason::kNone;
  if (request.mfr_mode) {
    const auto inv = model.invert(request.mfr_g_s, sp.u_limit_mm_s, gap_mm, sp.omega_limit_rpm);
    switch (inv.status) {
      case feeder::InversionStatus::kOk: sp.omega_asked_rpm = inv.omega_rpm; break;
      case feeder::InversionStatus::kBelowDragOutFloor:
        sp.omega_asked_rpm = 0.0;
        reason = ClampReason::kUnreachable;
        break;
      case feeder::InversionStatus::kAboveJamLimit:
        sp.omega_asked_rpm = sp.omega_limit_rpm;
        reason = ClampReason::kUnreachable;
        break;
      case feeder::InversionStatus::kNotFeedable: sp.omega_asked_rpm = 0.0; break;
    }
  } else {
    sp.omega_asked_rpm = std::max(0.0, request.omega_rpm);
  }

  double omega = sp.omega_asked_rpm;
  auto clamp_to = [&](double limit, ClampReason why) {
    if (omega > limit) {
      omega = limit;
      reason = why;
    }
  };
  if (override_.safe_stop) {
    omega = 0.0;
    reason = ClampReason::kFault;
  } else if (override_.screw_owned) {
    omega = override_.screw_omega_rpm;
    reason = ClampReason::kJamClearing;
  } else if (!request.enabled) {
    omega = 0.0;
    reason = ClampReason::kDisabled;
  } else {
    clamp_to(limits_.omega_max_rpm, ClampReason::kMaxSpeed);
    clamp_to(override_.omega_cap_rpm, ClampReason::kJamResumeCap);
    // While U is still coming up to its command, the jam limit is the start sequence at work.
    const bool u_ramping = plant.u_mm_s < sp.u_asked_mm_s - 1e-9;
    clamp_to(std::max(0.0, sp.omega_limit_rpm), u_ramping ? ClampReason::kSequencing : ClampReason::kJamMargin);
    // Increases are rate-limited from the last command; decreases take effect at once.
    clamp_to(std::max(0.0, omega_cmd_rpm_) + limits_.omega_ramp_rpm_s * dt_s, ClampReason::kRateLimit);
  }
  if (reason == ClampReason::kNone && holding_u) reason = ClampReason::kSequencing;

  sp.omega_cmd_rpm = omega;
  sp.clamp_reason = reason;
  omega_cmd_rpm_ = omega;
  u_cmd_mm_s_ = sp.u_cmd_mm_s;
  return sp;
}

}  // namespace afsd::control
