// Refitting the two MFR branch coefficients of the reduced-order model (docs/dem-feeder-validation.md;
// the paper's section 3.2) to observed mass flow rates, from DEM runs or from the rig.
//
// The model (feeder_model.hpp) is MFR = smax(a, b) with
//   a = phi_g        * A(U, delta),  A = rho_p U (delta - d_p) D_i               (gap-limited branch)
//   b = phi_s eta_s  * B(omega),     B = rho_p pi/4 (D_i^2 - D_s^2) L_eff omega/60 (screw-limited branch)
//   smax(a, b) = (a + b + sqrt((a - b)^2 + (k a)^2)) / 2, k = knee_smoothing (kept as it is).
// Both coefficients are fitted jointly, so the knee omega_c (where a = b) is free: it lies where the
// points put it, not where the present coefficients assume it. The least-squares problem
//   min sum_i (smax(a_i, b_i) - MFR_i)^2
// is solved by Levenberg-Marquardt from the present coefficients, with the Jacobian
//   d smax/d phi_g = A (1 + (a - b + k^2 a) / r) / 2,  d smax/d phi_s eta_s = B (1 - (a - b) / r) / 2,
//   r = sqrt((a - b)^2 + (k a)^2),
// and the covariance of the fitted coefficients s^2 (J^T J)^-1, s^2 = SSE / (n - p) (n points, p
// coefficients fitted), whose diagonal gives their standard errors.
//
// A coefficient is refitted only when the points hold it:
//   - at least `min_points_per_branch` points lie on its branch at the fitted coefficients (a > b:
//     gap branch, omega below omega_c; else screw branch): points on one branch carry almost no
//     information about the other's coefficient;
//   - its standard error is defined (n > p) and no larger than the change it proposes
//     |fitted - present|: a change within the fit's own uncertainty is not knowledge;
//   - it is physical, in (0, kMaxMfrCoefficient].
// A coefficient refused is held at its present value and the other is fitted again alone, and judged
// again (at most two fits). A calibration from one point can therefore never change a coefficient
// (it leaves no residual to measure an error with). Pure, no I/O.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "models/feeder/feeder_model.hpp"

namespace afsd::feeder {

struct MfrObservation {
  OperatingPoint point;
  double mfr_g_s = 0.0;  // observed, below jamming
};

// Packing-like coefficients outside (0, kMaxCoefficient] are not physical; such a fit is refused for
// that branch (it keeps its old value).
inline constexpr double kMaxMfrCoefficient = 1.0;

// The default of dem.calibration_min_points_per_branch.
inline constexpr std::size_t kDefaultMinPointsPerBranch = 3;

struct MfrFitSettings {
  std::size_t min_points_per_branch = kDefaultMinPointsPerBranch;  // >= 1
};

// What became of one coefficient.
enum class CoefficientVerdict {
  kFitted,        // the fitted value is in use
  kTooFewPoints,  // fewer than min_points_per_branch points on its branch
  kUndetermined,  // its standard error is undefined (no more points than coefficients, or J^T J singular)
  kUncertain,     // its standard error exceeds the change it proposes
  kUnphysical,    // the fitted value lies outside (0, kMaxMfrCoefficient]
};
const char* to_string(CoefficientVerdict verdict);

inline constexpr double kNotAvailable = std::numeric_limits<double>::quiet_NaN();

struct CoefficientFit {
  CoefficientVerdict verdict = CoefficientVerdict::kTooFewPoints;
  double present = 0.0;              // the value before the fit
  double value = 0.0;                // the value after: the fitted one when kFitted, else present
  double proposed = kNotAvailable;   // the least-squares value judged; NaN for kTooFewPoints
  double std_error = kNotAvailable;  // of `proposed`; NaN when undefined or not fitted
  std::size_t branch_points = 0;     // points on its branch in the fit that judged it
  bool fitted() const { return verdict == CoefficientVerdict::kFitted; }
};

struct MfrFit {
  MfrCoefficients coefficients;  // the values after the fit (knee_smoothing unchanged)
  CoefficientFit phi_gap;
  CoefficientFit phi_screw_eta;
  std::size_t min_points_per_branch = kDefaultMinPointsPerBranch;  // the setting it was judged with
  std::size_t gap_side_points = 0;  // at the coefficients after the fit: the gap branch dominates (omega < omega_c)
  std::size_t screw_side_points = 0;
  std::size_t used_points = 0;    // points that carry information (gap passes powder, something moves)
  double rms_residual_g_s = 0.0;  // of the model after the fit over the used points
};

// Fits phi_gap and phi_screw_eta of `model` (its geometry, particle size and density, and its
// coefficients as the starting point and as the kept values) to the observations. Observations at a
// gap that passes no particle, with U = omega = 0, negative or non-finite values are ignored.
MfrFit fit_mfr_coefficients(const FeederModel& model, const std::vector<MfrObservation>& observations,
                            const MfrFitSettings& settings = {});

// One coefficient's outcome in words, for the log and afsd-model, e.g.
//   "0.55 -> 0.7883 +- 0.0123 (fitted, 9 points on its branch)"
//   "0.243 kept (1 point on its branch, 3 needed)"
std::string describe(const CoefficientFit& c, std::size_t min_points_per_branch);

}  // namespace afsd::feeder
