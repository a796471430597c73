// Refitting the two MFR branch coefficients of the reduced-order model (DESIGN.md section 3; the
// paper's section 3.2) to observed mass flow rates, from DEM runs or from the rig.
//
// The model (feeder_model.hpp) is MFR = smax(a, b) with
//   a = phi_g        * A(U, delta),  A = rho_p U (delta - d_p) D_i               (gap-limited branch)
//   b = phi_s eta_s  * B(omega),     B = rho_p pi/4 (D_i^2 - D_s^2) L_eff omega/60 (screw-limited branch)
//   smax(a, b) = (a + b + sqrt((a - b)^2 + (k a)^2)) / 2, k = knee_smoothing (kept as it is).
// phi_g and phi_s eta_s enter linearly inside a and b, so the least-squares problem
//   min sum_i (smax(a_i, b_i) - MFR_i)^2
// has two unknowns; it is solved by Levenberg-Marquardt from the present coefficients, with the
// Jacobian d smax/d phi_g = A (1 + (a - b + k^2 a) / r) / 2, d smax/d phi_s eta_s = B (1 - (a - b) / r) / 2,
// r = sqrt((a - b)^2 + (k a)^2).
//
// A branch is only refitted when at least one point lies on its side of the knee (a > b: gap side,
// omega below omega_c; else screw side): points on one side carry almost no information about the
// other branch's coefficient, so that coefficient keeps its old value. The sides are those of the
// fitted coefficients, found by refitting until they stop changing; where freeing a branch moves its
// points across the knee and holding it moves them back, only the branch freed in every round is
// fitted. A coefficient reported fitted is a least-squares minimum in its direction. Pure, no I/O.
#pragma once

#include <cstddef>
#include <vector>

#include "models/feeder/feeder_model.hpp"

namespace afsd::feeder {

struct MfrObservation {
  OperatingPoint point;
  double mfr_g_s = 0.0;  // observed, below jamming
};

struct MfrFit {
  MfrCoefficients coefficients;      // the fitted ones; a branch without points keeps the old value
  bool phi_gap_fitted = false;
  bool phi_screw_eta_fitted = false;
  std::size_t gap_side_points = 0;   // points where the gap branch dominates (omega < omega_c)
  std::size_t screw_side_points = 0;
  std::size_t used_points = 0;       // points that carry information (gap passes powder, something moves)
  double rms_residual_g_s = 0.0;     // of the fitted model over the used points
};

// Packing-like coefficients outside (0, kMaxCoefficient] are not physical; such a fit is refused for
// that branch (it keeps its old value).
inline constexpr double kMaxMfrCoefficient = 1.0;

// Fits phi_gap and phi_screw_eta of `model` (its geometry, particle size and density, and its
// coefficients as the starting point and as the kept values) to the observations. Observations at a
// gap that passes no particle, with U = omega = 0, negative or non-finite values are ignored.
MfrFit fit_mfr_coefficients(const FeederModel& model, const std::vector<MfrObservation>& observations);

}  // namespace afsd::feeder
