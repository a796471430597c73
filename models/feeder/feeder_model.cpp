#include "models/feeder/feeder_model.hpp"

#include <algorithm>

namespace afsd::feeder {

const char* to_string(InversionStatus status) {
  switch (status) {
    case InversionStatus::kOk: return "ok";
    case InversionStatus::kBelowDragOutFloor: return "below the drag-out floor";
    case InversionStatus::kAboveJamLimit: return "not reachable below the jam boundary";
    case InversionStatus::kNotFeedable: return "gap passes no powder";
  }
  return "unknown";
}

FeederModel::FeederModel(const ScrewGeometry& geometry, const PowderPhysics& powder, const MfrCoefficients& mfr)
    : geometry_(geometry), powder_(powder), mfr_(mfr) {
  const double rho_g_mm3 = density_g_mm3(powder.density_kg_m3);
  const double area_mm2 = annulus_area_mm2(geometry);
  omega_per_gap_flux_ = 60.0 * geometry.funnel_inner_diameter_mm / (area_mm2 * effective_pitch_mm(geometry));
  gap_mass_per_mm2_ = rho_g_mm3 * mfr.phi_gap * geometry.funnel_inner_diameter_mm;
  screw_mass_per_rev_g_ = rho_g_mm3 * mfr.phi_screw_eta * area_mm2 * effective_pitch_mm(geometry);
  nmfr_per_mfr_ = 1.0 / (area_mm2 * rho_g_mm3);
}

Inversion FeederModel::invert(double target_mfr_g_s, double u_mm_s, double gap_mm, double omega_limit_rpm) const {
  Inversion result;
  const double gap_branch = mfr_gap_g_s(u_mm_s, gap_mm);
  if (gap_branch <= 0.0) return result;  // kNotFeedable

  result.mfr_min_g_s = mfr_g_s({u_mm_s, 0.0, gap_mm});
  result.mfr_max_g_s = mfr_g_s({u_mm_s, omega_limit_rpm, gap_mm});
  if (target_mfr_g_s < result.mfr_min_g_s) {
    result.status = InversionStatus::kBelowDragOutFloor;
    return result;
  }
  const double eps = mfr_.knee_smoothing * gap_branch;
  // target >= smax(a, 0) > a, so the denominator is positive.
  const double screw_branch = target_mfr_g_s - eps * eps / (4.0 * (target_mfr_g_s - gap_branch));
  const double omega_rpm = std::max(0.0, 60.0 * screw_branch / screw_mass_per_rev_g_);
  if (omega_rpm > omega_limit_rpm) {
    result.status = InversionStatus::kAboveJamLimit;
    return result;
  }
  result.status = InversionStatus::kOk;
  result.omega_rpm = omega_rpm;
  return result;
}

}  // namespace afsd::feeder
