#include "models/feeder/mfr_fit.hpp"

#include <array>
#include <cmath>
#include <cstdio>

namespace afsd::feeder {

namespace {

// One usable observation with its branch bases A and B (the branches at unit coefficients).
struct Basis {
  double gap_basis_g_s = 0.0;    // A
  double screw_basis_g_s = 0.0;  // B
  double mfr_g_s = 0.0;
};

struct Parameters {
  double phi_gap = 0.0;
  double phi_screw_eta = 0.0;
};

// Which coefficients a fit frees; the others are held.
struct Freed {
  bool gap = false;
  bool screw = false;
  std::size_t count() const { return (gap ? 1u : 0u) + (screw ? 1u : 0u); }
};

// smax(a, b) and its partial derivatives in a and b (see the header).
struct SmoothMax {
  double value = 0.0, d_a = 0.0, d_b = 0.0;
};
SmoothMax smooth_max(double a, double b, double k) {
  const double diff = a - b;
  const double r = std::sqrt(diff * diff + k * k * a * a);
  SmoothMax s;
  s.value = 0.5 * (a + b + r);
  if (r > 0.0) {
    s.d_a = 0.5 * (1.0 + (diff + k * k * a) / r);
    s.d_b = 0.5 * (1.0 - diff / r);
  } else {
    s.d_a = s.d_b = 0.5;  // a = b = 0: the two branches share the slope
  }
  return s;
}

double sum_of_squares(const std::vector<Basis>& points, const Parameters& p, double k) {
  double sse = 0.0;
  for (const Basis& o : points) {
    const double res =
        smooth_max(p.phi_gap * o.gap_basis_g_s, p.phi_screw_eta * o.screw_basis_g_s, k).value - o.mfr_g_s;
    sse += res * res;
  }
  return sse;
}

// J^T J and J^T r at p for the freed parameters; a held parameter has a zero row and column.
struct NormalEquations {
  double gg = 0.0, gs = 0.0, ss = 0.0;  // J^T J
  double g = 0.0, s = 0.0;              // J^T r
};
NormalEquations normal_equations(const std::vector<Basis>& points, const Parameters& p, double k, Freed freed) {
  NormalEquations n;
  for (const Basis& o : points) {
    const SmoothMax m = smooth_max(p.phi_gap * o.gap_basis_g_s, p.phi_screw_eta * o.screw_basis_g_s, k);
    const double jg = freed.gap ? m.d_a * o.gap_basis_g_s : 0.0;
    const double js = freed.screw ? m.d_b * o.screw_basis_g_s : 0.0;
    const double res = o.mfr_g_s - m.value;
    n.gg += jg * jg;
    n.gs += jg * js;
    n.ss += js * js;
    n.g += jg * res;
    n.s += js * res;
  }
  return n;
}

// Levenberg-Marquardt over the freed parameters; the others stay.
Parameters levenberg_marquardt(const std::vector<Basis>& points, Parameters p, double k, Freed freed) {
  constexpr int kMaxIterations = 200;
  constexpr double kRelativeStep = 1e-13;
  double lambda = 1e-3;
  double sse = sum_of_squares(points, p, k);
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const NormalEquations n = normal_equations(points, p, k, freed);
    bool improved = false;
    while (!improved && lambda < 1e12) {
      // (J^T J + lambda diag(J^T J)) delta = J^T r.
      const double a00 = n.gg * (1.0 + lambda), a11 = n.ss * (1.0 + lambda), a01 = n.gs;
      double dg = 0.0, ds = 0.0;
      if (freed.gap && freed.screw) {
        const double det = a00 * a11 - a01 * a01;
        if (det <= 0.0) return p;
        dg = (n.g * a11 - n.s * a01) / det;
        ds = (a00 * n.s - a01 * n.g) / det;
      } else if (freed.gap && a00 > 0.0) {
        dg = n.g / a00;
      } else if (freed.screw && a11 > 0.0) {
        ds = n.s / a11;
      } else {
        return p;
      }
      const Parameters next{p.phi_gap + dg, p.phi_screw_eta + ds};
      const double next_sse = sum_of_squares(points, next, k);
      if (next_sse <= sse) {
        const bool converged = std::abs(dg) <= kRelativeStep * std::abs(p.phi_gap) &&
                               std::abs(ds) <= kRelativeStep * std::abs(p.phi_screw_eta);
        p = next;
        sse = next_sse;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (converged) return p;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) return p;  // no step lowers the sum any further
  }
  return p;
}

// Standard errors of the freed parameters at p: sqrt of the diagonal of s^2 (J^T J)^-1 with
// s^2 = SSE / (n - freed). NaN where undefined: no residual degree of freedom, or J^T J singular.
Parameters standard_errors(const std::vector<Basis>& points, const Parameters& p, double k, Freed freed) {
  Parameters se{kNotAvailable, kNotAvailable};
  const std::size_t n_points = points.size();
  if (n_points <= freed.count()) return se;
  const NormalEquations n = normal_equations(points, p, k, freed);
  const double s2 = sum_of_squares(points, p, k) / static_cast<double>(n_points - freed.count());
  constexpr double kSingular = 1e-12;  // relative determinant below which J^T J counts as singular
  if (freed.gap && freed.screw) {
    const double det = n.gg * n.ss - n.gs * n.gs;
    if (!(det > kSingular * n.gg * n.ss)) return se;
    se.phi_gap = std::sqrt(s2 * n.ss / det);
    se.phi_screw_eta = std::sqrt(s2 * n.gg / det);
  } else if (freed.gap && n.gg > 0.0) {
    se.phi_gap = std::sqrt(s2 / n.gg);
  } else if (freed.screw && n.ss > 0.0) {
    se.phi_screw_eta = std::sqrt(s2 / n.ss);
  }
  return se;
}

bool physical(double coefficient) {
  return std::isfinite(coefficient) && coefficient > 0.0 && coefficient <= kMaxMfrCoefficient;
}

// Judges one freed coefficient of a fit (see the header); false when it is refused.
bool judge(CoefficientFit& c, double proposed, double std_error, std::size_t branch_points, std::size_t min_points) {
  c.branch_points = branch_points;
  c.proposed = kNotAvailable;
  c.std_error = kNotAvailable;
  if (branch_points < min_points) {
    c.verdict = CoefficientVerdict::kTooFewPoints;
    return false;
  }
  c.proposed = proposed;
  c.std_error = std_error;
  if (!physical(proposed)) {
    c.verdict = CoefficientVerdict::kUnphysical;
  } else if (!std::isfinite(std_error)) {
    c.verdict = CoefficientVerdict::kUndetermined;
  } else if (std_error > std::abs(proposed - c.present)) {
    c.verdict = CoefficientVerdict::kUncertain;
  } else {
    c.verdict = CoefficientVerdict::kFitted;
    return true;
  }
  return false;
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

std::string points_text(std::size_t n) { return std::to_string(n) + (n == 1 ? " point" : " points"); }

}  // namespace

const char* to_string(CoefficientVerdict verdict) {
  switch (verdict) {
    case CoefficientVerdict::kFitted: return "fitted";
    case CoefficientVerdict::kTooFewPoints: return "too few points on its branch";
    case CoefficientVerdict::kUndetermined: return "standard error undefined";
    case CoefficientVerdict::kUncertain: return "standard error larger than the change";
    case CoefficientVerdict::kUnphysical: return "fit outside (0, 1]";
  }
  return "unknown";
}

MfrFit fit_mfr_coefficients(const FeederModel& model, const std::vector<MfrObservation>& observations,
                            const MfrFitSettings& settings) {
  const MfrCoefficients present = model.mfr_coefficients();
  const double k = present.knee_smoothing;
  // The branches at unit coefficients give A and B for each point.
  const FeederModel unit(model.geometry(), model.powder(), MfrCoefficients{1.0, 1.0, k});
  std::vector<Basis> points;
  points.reserve(observations.size());
  for (const MfrObservation& o : observations) {
    const OperatingPoint& op = o.point;
    const bool finite =
        std::isfinite(op.u_mm_s) && std::isfinite(op.omega_rpm) && std::isfinite(op.gap_mm) && std::isfinite(o.mfr_g_s);
    if (!finite || o.mfr_g_s < 0.0 || op.u_mm_s < 0.0 || op.omega_rpm < 0.0) continue;
    if (op.gap_mm <= model.powder().particle_size_mm) continue;  // the model says 0 whatever the coefficients
    const Basis b{unit.mfr_gap_g_s(op.u_mm_s, op.gap_mm), unit.mfr_screw_g_s(op.omega_rpm), o.mfr_g_s};
    if (b.gap_basis_g_s <= 0.0 && b.screw_basis_g_s <= 0.0) continue;
    points.push_back(b);
  }

  MfrFit fit;
  fit.coefficients = present;
  fit.min_points_per_branch = settings.min_points_per_branch;
  fit.used_points = points.size();
  fit.phi_gap.present = fit.phi_gap.value = present.phi_gap;
  fit.phi_screw_eta.present = fit.phi_screw_eta.value = present.phi_screw_eta;
  auto count_sides = [&](const Parameters& at, std::size_t& gap_side, std::size_t& screw_side) {
    gap_side = screw_side = 0;
    for (const Basis& o : points) {
      if (at.phi_gap * o.gap_basis_g_s > at.phi_screw_eta * o.screw_basis_g_s) ++gap_side;
      else ++screw_side;
    }
  };

  // Fit what is freed, judge it, hold what is refused and fit the rest again: a second fit at most,
  // of one coefficient. A coefficient's last verdict stands.
  const Parameters start{present.phi_gap, present.phi_screw_eta};
  Parameters accepted = start;
  Freed freed{true, true};
  while (freed.count() > 0) {
    const Parameters fitted = levenberg_marquardt(points, start, k, freed);
    const Parameters se = standard_errors(points, fitted, k, freed);
    std::size_t gap_side = 0, screw_side = 0;
    count_sides(fitted, gap_side, screw_side);
    const Freed kept{
        freed.gap && judge(fit.phi_gap, fitted.phi_gap, se.phi_gap, gap_side, settings.min_points_per_branch),
        freed.screw && judge(fit.phi_screw_eta, fitted.phi_screw_eta, se.phi_screw_eta, screw_side,
                             settings.min_points_per_branch)};
    if (kept.count() == freed.count()) {
      accepted = fitted;
      break;
    }
    freed = kept;
  }
  fit.coefficients.phi_gap = accepted.phi_gap;
  fit.coefficients.phi_screw_eta = accepted.phi_screw_eta;
  fit.phi_gap.value = accepted.phi_gap;
  fit.phi_screw_eta.value = accepted.phi_screw_eta;
  count_sides(accepted, fit.gap_side_points, fit.screw_side_points);
  if (!points.empty()) {
    fit.rms_residual_g_s = std::sqrt(sum_of_squares(points, accepted, k) / static_cast<double>(points.size()));
  }
  return fit;
}

std::string describe(const CoefficientFit& c, std::size_t min_points_per_branch) {
  const std::string on_branch = points_text(c.branch_points) + " on its branch";
  switch (c.verdict) {
    case CoefficientVerdict::kFitted:
      return number(c.present) + " -> " + number(c.value) + " +- " + number(c.std_error) + " (fitted, " + on_branch +
             ")";
    case CoefficientVerdict::kTooFewPoints:
      return number(c.present) + " kept (" + on_branch + ", " + std::to_string(min_points_per_branch) + " needed)";
    case CoefficientVerdict::kUndetermined:
      return number(c.present) + " kept (the fit " + number(c.proposed) + " from " + on_branch +
             " has no standard error: the points do not determine it)";
    case CoefficientVerdict::kUncertain:
      return number(c.present) + " kept (the fit " + number(c.proposed) + " +- " + number(c.std_error) + " from " +
             on_branch + " changes it by less than its standard error)";
    case CoefficientVerdict::kUnphysical:
      return number(c.present) + " kept (the fit " + number(c.proposed) + " from " + on_branch + " lies outside (0, " +
             number(kMaxMfrCoefficient) + "])";
  }
  return number(c.present);
}

}  // namespace afsd::feeder
