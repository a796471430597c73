// The feeder control policy (docs/architecture.md section 3, "update"): from the operator's request and the
// measured plant, the screw and traverse setpoints, each clamp with its reason.
//
//   omega_cmd = min(omega_asked, (1 - margin) * omega_jam(U_lim, delta), omega_max), rate-limited up,
//   U_lim = min(U_measured, U asked by the operator),
//
// so a U drop (measured or commanded) pulls omega down in the same cycle. Sequencing keeps RF below
// the boundary in transients: U is never commanded below the speed the present screw speed needs
// (start: omega waits for U; stop and U drops: U waits for omega). Pure computation, no allocation.
#pragma once

#include <cstdint>

#include "models/feeder/feeder_model.hpp"

namespace afsd::control {

// Why omega_cmd differs from omega_asked (or U_cmd from U asked). Order is not priority.
enum class ClampReason : std::uint8_t {
  kNone = 0,
  kJamMargin,     // held at (1 - margin) * omega_jam
  kMaxSpeed,      // held at omega_max_rpm (or U at u_max_mm_s)
  kRateLimit,     // increase limited to omega_ramp_rpm_s
  kFault,         // a drive fault, lost heartbeat or bus-off: safe stop
  kDisabled,      // the operator has not enabled feeding
  kSequencing,    // start or stop sequence: omega waits for U, or U waits for omega
  kJamClearing,   // the jam supervisor owns the screw (stop, reverse, forward)
  kJamResumeCap,  // resumed after a jam at a reduced speed
  kUnreachable,   // the MFR target is below the drag-out floor or above the boundary
};

const char* to_string(ClampReason reason);

struct ControlLimits {
  double jam_margin_fraction = 0.2;
  double omega_max_rpm = 120.0;
  double u_max_mm_s = 30.0;
  double omega_ramp_rpm_s = 60.0;
  double stopped_omega_rpm = 0.5;  // |omega| below this counts as stopped for sequencing
};

struct OperatorRequest {
  bool enabled = false;
  bool mfr_mode = false;  // true: follow mfr_g_s through the model; false: follow omega_rpm
  double omega_rpm = 0.0;
  double mfr_g_s = 0.0;
  double u_mm_s = 0.0;
};

struct PlantState {
  double u_mm_s = 0.0;     // measured traverse speed
  double omega_rpm = 0.0;  // measured screw speed (negative while reversing)
};

struct Setpoint {
  double omega_asked_rpm = 0.0;  // the operator's omega, or the omega inverted from the MFR target
  double omega_cmd_rpm = 0.0;
  double u_asked_mm_s = 0.0;
  double u_cmd_mm_s = 0.0;
  double u_limit_mm_s = 0.0;     // the U the jam limit was computed for
  double omega_limit_rpm = 0.0;  // (1 - margin) * omega_jam(u_limit_mm_s)
  ClampReason clamp_reason = ClampReason::kDisabled;
};

// Overrides from outside the policy for this cycle (the jam supervisor, the fault handling).
struct Override {
  bool safe_stop = false;    // fault: omega to zero at once, U held until the screw stopped
  bool screw_owned = false;  // jam clearing: omega_cmd = screw_omega_rpm, U held
  double screw_omega_rpm = 0.0;
  double omega_cap_rpm = 1e300;  // resume after a jam at a reduced speed
};

class ControlPolicy {
 public:
  explicit ControlPolicy(const ControlLimits& limits) : limits_(limits) {}

  const ControlLimits& limits() const { return limits_; }
  void set_limits(const ControlLimits& limits) { limits_ = limits; }

  // One decision, once per cycle of length dt_s.
  Setpoint update(const feeder::FeederModel& model, double gap_mm, const OperatorRequest& request,
                  const PlantState& plant, const Override& override_, double dt_s);

  // The last commands (the rate limit starts from them).
  double last_omega_cmd_rpm() const { return omega_cmd_rpm_; }
  double last_u_cmd_mm_s() const { return u_cmd_mm_s_; }

 private:
  ControlLimits limits_;
  double omega_cmd_rpm_ = 0.0;
  double u_cmd_mm_s_ = 0.0;
};

}  // namespace afsd::control
