// Reduced-order model of the AFSD powder screw feeder.
//
// Equations from Nan et al., "Analysis of the screw feeding process in powder-based additive friction
// stir deposition", sections 3.1.3 and 3.2; docs/architecture.md section 5 says where each
// equation lives. This file is the jamming boundary: RF (Eqs. 11-13), RF_crit (Table 4) and the closed-form
// jam speed. Units are in the names; lengths are mm, speeds mm/s and rpm, flows mm^3/s, masses g.
//
// Everything here is pure and allocation-free so the real-time loop can call evaluate() every cycle.
#pragma once

#include <cmath>
#include <limits>

namespace afsd::feeder {

// phi_th of Eqs. (11) and (12): "assumed to be 0.5 for reference". It cancels in RF.
inline constexpr double kReferencePackingFraction = 0.5;

inline constexpr double kPi = 3.14159265358979323846;

struct ScrewGeometry {
  double funnel_inner_diameter_mm = 20.0;  // D_i
  double blade_diameter_mm = 16.0;         // D_b
  double shaft_diameter_mm = 8.0;          // D_s
  double pitch_mm = 8.0;                   // p (assumed: the paper does not give it)
  double blade_thickness_mm = 2.0;         // t_s (assumed: the paper does not give it)
};

// The effective pitch of Eq. (11). The paper prints "p . t_s", which is not a length, so a volume rate
// cannot come out of it; p - t_s (the free axial length of one flight) is the usual screw-conveyor
// term. This is the one place that choice is made.
inline double effective_pitch_mm(const ScrewGeometry& g) { return g.pitch_mm - g.blade_thickness_mm; }

// pi/4 (D_i^2 - D_s^2): the annulus between funnel and shaft, used in Eqs. (11) and (14).
inline double annulus_area_mm2(const ScrewGeometry& g) {
  return kPi / 4.0 *
         (g.funnel_inner_diameter_mm * g.funnel_inner_diameter_mm - g.shaft_diameter_mm * g.shaft_diameter_mm);
}

// Eq. (11): theoretical maximum delivery of the screw, mm^3/s.
inline double q_screw_mm3_s(const ScrewGeometry& g, double omega_rpm, double phi_th = kReferencePackingFraction) {
  return annulus_area_mm2(g) * effective_pitch_mm(g) * omega_rpm / 60.0 * phi_th;
}

// Eq. (12): theoretical take-away through the gap, mm^3/s, with the particle velocity taken as U and
// the effective gap delta - d_p. Zero when the gap does not pass a particle (delta <= d_p).
inline double q_gap_mm3_s(const ScrewGeometry& g, double gap_mm, double particle_size_mm, double u_mm_s,
                          double phi_th = kReferencePackingFraction) {
  const double effective_gap_mm = gap_mm - particle_size_mm;
  if (effective_gap_mm <= 0.0) return 0.0;
  return u_mm_s * effective_gap_mm * g.funnel_inner_diameter_mm * phi_th;
}

// Eq. (13): RF = Q_screw / Q_gap. Nothing fed (Q_screw = 0) is RF 0 even when nothing can leave;
// anything fed into a closed gap (Q_gap = 0) is RF = +inf.
inline double flow_ratio(double q_screw, double q_gap) {
  if (q_screw <= 0.0) return 0.0;
  if (q_gap <= 0.0) return std::numeric_limits<double>::infinity();
  return q_screw / q_gap;
}

// Calibration coefficients of the two-regime MFR model (docs/architecture.md section 5). The DEM thread and
// measured data refine them; the powder files carry the defaults.
struct MfrCoefficients {
  double phi_gap = 0.55;         // phi_g: packing of the layer dragged out through the gap
  double phi_screw_eta = 0.243;  // phi_s * eta_s: fill times volumetric efficiency of the screw
  double knee_smoothing = 0.3;   // width of the smooth maximum, as a fraction of the gap branch
};

struct PowderPhysics {
  double density_kg_m3 = 2700.0;   // rho_p, Table 1
  double particle_size_mm = 0.91;  // d_p = D50, Table 1
  double rf_crit = 5.0;            // Table 4
};

struct OperatingPoint {
  double u_mm_s = 0.0;     // traverse speed U
  double omega_rpm = 0.0;  // screw speed omega
  double gap_mm = 0.0;     // delta
};

// One full evaluation of the model at an operating point.
struct Evaluation {
  double rf = 0.0;              // Eq. (13)
  double rf_crit = 0.0;         // Table 4 (or a fitted value)
  double omega_jam_rpm = 0.0;   // closed-form jam speed at this U and delta
  double omega_knee_rpm = 0.0;  // omega_c, where the gap- and screw-limited branches meet
  double mfr_g_s = 0.0;         // mass flow rate
  double nmfr_mm_s = 0.0;       // Eq. (14)
  double margin = 0.0;          // 1 - RF/RF_crit: share of the boundary left; negative when jammed
  bool jammed = false;          // RF > RF_crit
  bool feedable = false;        // delta > d_p: the gap passes a particle at all
};

enum class InversionStatus {
  kOk,                 // omega_rpm gives the target
  kBelowDragOutFloor,  // the gap branch alone already delivers more than asked
  kAboveJamLimit,      // the target needs omega above the given limit (the jam boundary)
  kNotFeedable,        // delta <= d_p or U = 0: the gap takes nothing away
};

struct Inversion {
  InversionStatus status = InversionStatus::kNotFeedable;
  double omega_rpm = 0.0;    // the speed to command (valid when status is kOk)
  double mfr_min_g_s = 0.0;  // drag-out floor: MFR at omega = 0
  double mfr_max_g_s = 0.0;  // MFR at the limit speed
};

const char* to_string(InversionStatus status);

// The model for one rig and one powder. Construction precomputes the geometric constants so that
// evaluate() is a handful of flops.
class FeederModel {
 public:
  FeederModel(const ScrewGeometry& geometry, const PowderPhysics& powder, const MfrCoefficients& mfr);

  const ScrewGeometry& geometry() const { return geometry_; }
  const PowderPhysics& powder() const { return powder_; }
  const MfrCoefficients& mfr_coefficients() const { return mfr_; }

  // Closed form of RF(omega) = RF_crit solved for omega (Eqs. 11-13):
  //   omega_jam = RF_crit * 60 * U (delta - d_p) D_i / (pi/4 (D_i^2 - D_s^2) L_eff).
  // Zero when the gap passes nothing (delta <= d_p) or U <= 0: no speed is safe then.
  double omega_jam_rpm(double u_mm_s, double gap_mm) const {
    const double effective_gap_mm = gap_mm - powder_.particle_size_mm;
    if (effective_gap_mm <= 0.0 || u_mm_s <= 0.0) return 0.0;
    return powder_.rf_crit * u_mm_s * effective_gap_mm * omega_per_gap_flux_;
  }

  // RF at an operating point (Eq. 13 with Eqs. 11 and 12).
  double rf(const OperatingPoint& op) const {
    return flow_ratio(q_screw_mm3_s(geometry_, op.omega_rpm),
                      q_gap_mm3_s(geometry_, op.gap_mm, powder_.particle_size_mm, op.u_mm_s));
  }

  // Gap-limited branch: MFR_gap = rho_p phi_g U (delta - d_p) D_i, g/s.
  double mfr_gap_g_s(double u_mm_s, double gap_mm) const {
    const double effective_gap_mm = gap_mm - powder_.particle_size_mm;
    if (effective_gap_mm <= 0.0 || u_mm_s <= 0.0) return 0.0;
    return gap_mass_per_mm2_ * u_mm_s * effective_gap_mm;
  }

  // Screw-limited branch: MFR_screw = rho_p phi_s eta_s pi/4 (D_i^2 - D_s^2) L_eff omega/60, g/s.
  double mfr_screw_g_s(double omega_rpm) const { return screw_mass_per_rev_g_ * omega_rpm / 60.0; }

  // omega_c: the speed at which the two branches meet. Grows linearly with U (paper section 3.2.1).
  double omega_knee_rpm(double u_mm_s, double gap_mm) const {
    return 60.0 * mfr_gap_g_s(u_mm_s, gap_mm) / screw_mass_per_rev_g_;
  }

  // The two-regime MFR below jamming: the branches joined by the smooth maximum
  //   smax(a, b) = (a + b + sqrt((a - b)^2 + eps^2)) / 2,  eps = knee_smoothing * a.
  // Nothing leaves a closed gap (delta <= d_p), whatever the screw does.
  double mfr_g_s(const OperatingPoint& op) const {
    if (op.gap_mm <= powder_.particle_size_mm) return 0.0;
    const double gap_branch = mfr_gap_g_s(op.u_mm_s, op.gap_mm);
    const double screw_branch = mfr_screw_g_s(op.omega_rpm);
    const double eps = mfr_.knee_smoothing * gap_branch;
    const double diff = gap_branch - screw_branch;
    return 0.5 * (gap_branch + screw_branch + std::sqrt(diff * diff + eps * eps));
  }

  // Eq. (14): NMFR = MFR / (pi/4 rho_p (D_i^2 - D_s^2)), mm/s.
  double nmfr_mm_s(double mfr_g_s) const { return mfr_g_s * nmfr_per_mfr_; }

  // The full evaluation the loop runs each cycle.
  Evaluation evaluate(const OperatingPoint& op) const {
    Evaluation e;
    e.feedable = op.gap_mm > powder_.particle_size_mm;
    e.rf = rf(op);
    e.rf_crit = powder_.rf_crit;
    e.omega_jam_rpm = omega_jam_rpm(op.u_mm_s, op.gap_mm);
    e.omega_knee_rpm = omega_knee_rpm(op.u_mm_s, op.gap_mm);
    e.mfr_g_s = mfr_g_s(op);
    e.nmfr_mm_s = nmfr_mm_s(e.mfr_g_s);
    e.margin = 1.0 - e.rf / e.rf_crit;
    e.jammed = e.rf > e.rf_crit;
    return e;
  }

  // Inverse of mfr_g_s in omega, closed form of the smooth maximum:
  //   smax(a, b) = m  <=>  b = m - eps^2 / (4 (m - a)),  for m > smax(a, 0).
  // omega_limit_rpm caps the answer (pass the jam speed, or the jam speed less the control margin).
  Inversion invert(double target_mfr_g_s, double u_mm_s, double gap_mm, double omega_limit_rpm) const;

 private:
  ScrewGeometry geometry_;
  PowderPhysics powder_;
  MfrCoefficients mfr_;
  double omega_per_gap_flux_;    // 60 D_i / (pi/4 (D_i^2 - D_s^2) L_eff), rpm per (mm^2/s)
  double gap_mass_per_mm2_;      // rho_p phi_g D_i, g per mm^2 of U * (delta - d_p)
  double screw_mass_per_rev_g_;  // rho_p phi_s eta_s pi/4 (D_i^2 - D_s^2) L_eff
  double nmfr_per_mfr_;          // 1 / (pi/4 rho_p (D_i^2 - D_s^2))
};

// kg/m^3 to g/mm^3.
inline constexpr double density_g_mm3(double density_kg_m3) { return density_kg_m3 * 1e-6; }

}  // namespace afsd::feeder
