#include "models/feeder/mfr_fit.hpp"

#include <array>
#include <cmath>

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
    const double res = smooth_max(p.phi_gap * o.gap_basis_g_s, p.phi_screw_eta * o.screw_basis_g_s, k).value - o.mfr_g_s;
    sse += res * res;
  }
  return sse;
}

// Levenberg-Marquardt over the parameters that `fit_gap` / `fit_screw` free; the others stay.
Parameters levenberg_marquardt(const std::vector<Basis>& points, Parameters p, double k, bool fit_gap, bool fit_screw) {
  constexpr int kMaxIterations = 200;
  constexpr double kRelativeStep = 1e-13;
  double lambda = 1e-3;
  double sse = sum_of_squares(points, p, k);
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    // Normal equations J^T J and J^T r for the two parameters.
    std::array<double, 3> jtj{};  // [gg, gs, ss]
    std::array<double, 2> jtr{};  // [g, s]
    for (const Basis& o : points) {
      const SmoothMax s = smooth_max(p.phi_gap * o.gap_basis_g_s, p.phi_screw_eta * o.screw_basis_g_s, k);
      const double jg = fit_gap ? s.d_a * o.gap_basis_g_s : 0.0;
      const double js = fit_screw ? s.d_b * o.screw_basis_g_s : 0.0;
      const double res = o.mfr_g_s - s.value;
      jtj[0] += jg * jg;
      jtj[1] += jg * js;
      jtj[2] += js * js;
      jtr[0] += jg * res;
      jtr[1] += js * res;
    }
    bool improved = false;
    while (!improved && lambda < 1e12) {
      // (J^T J + lambda diag(J^T J)) delta = J^T r; a fixed parameter has a zero row: its step is 0.
      const double a00 = jtj[0] * (1.0 + lambda), a11 = jtj[2] * (1.0 + lambda), a01 = jtj[1];
      double dg = 0.0, ds = 0.0;
      if (fit_gap && fit_screw) {
        const double det = a00 * a11 - a01 * a01;
        if (det <= 0.0) return p;
        dg = (jtr[0] * a11 - jtr[1] * a01) / det;
        ds = (a00 * jtr[1] - a01 * jtr[0]) / det;
      } else if (fit_gap && a00 > 0.0) {
        dg = jtr[0] / a00;
      } else if (fit_screw && a11 > 0.0) {
        ds = jtr[1] / a11;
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

bool physical(double coefficient) {
  return std::isfinite(coefficient) && coefficient > 0.0 && coefficient <= kMaxMfrCoefficient;
}

}  // namespace

MfrFit fit_mfr_coefficients(const FeederModel& model, const std::vector<MfrObservation>& observations) {
  const MfrCoefficients old = model.mfr_coefficients();
  const double k = old.knee_smoothing;
  // The branches at unit coefficients give A and B for each point.
  const FeederModel unit(model.geometry(), model.powder(), MfrCoefficients{1.0, 1.0, k});
  std::vector<Basis> points;
  points.reserve(observations.size());
  for (const MfrObservation& o : observations) {
    const OperatingPoint& op = o.point;
    const bool finite = std::isfinite(op.u_mm_s) && std::isfinite(op.omega_rpm) && std::isfinite(op.gap_mm) &&
                        std::isfinite(o.mfr_g_s);
    if (!finite || o.mfr_g_s < 0.0 || op.u_mm_s < 0.0 || op.omega_rpm < 0.0) continue;
    if (op.gap_mm <= model.powder().particle_size_mm) continue;  // the model says 0 whatever the coefficients
    const Basis b{unit.mfr_gap_g_s(op.u_mm_s, op.gap_mm), unit.mfr_screw_g_s(op.omega_rpm), o.mfr_g_s};
    if (b.gap_basis_g_s <= 0.0 && b.screw_basis_g_s <= 0.0) continue;
    points.push_back(b);
  }

  MfrFit fit;
  fit.coefficients = old;
  fit.used_points = points.size();
  Parameters p{old.phi_gap, old.phi_screw_eta};
  auto count_sides = [&](const Parameters& at, std::size_t& gap_side, std::size_t& screw_side) {
    gap_side = screw_side = 0;
    for (const Basis& o : points) {
      if (at.phi_gap * o.gap_basis_g_s > at.phi_screw_eta * o.screw_basis_g_s) ++gap_side; else ++screw_side;
    }
  };
  // Which side a point lies on depends on the coefficients being fitted: a branch's coefficient is
  // freed when points lie on its side; classify, fit, classify again until the freed set stops
  // changing (a few rounds at most). When it cycles (freeing a branch moves its points across the
  // knee, holding it moves them back), only the branches freed in every round are fitted: the points
  // do not hold the other coefficient, which keeps its old value.
  std::size_t gap_side = 0, screw_side = 0;
  count_sides(p, gap_side, screw_side);
  bool free_gap = gap_side > 0, free_screw = screw_side > 0;
  bool always_gap = free_gap, always_screw = free_screw;
  Parameters fitted = p;
  bool settled = false;
  for (int round = 0; round < 4 && !settled; ++round) {
    fitted = levenberg_marquardt(points, p, k, free_gap, free_screw);
    count_sides(fitted, gap_side, screw_side);
    settled = (gap_side > 0) == free_gap && (screw_side > 0) == free_screw;
    free_gap = gap_side > 0;
    free_screw = screw_side > 0;
    always_gap = always_gap && free_gap;
    always_screw = always_screw && free_screw;
  }
  if (!settled) {
    free_gap = always_gap;
    free_screw = always_screw;
    fitted = levenberg_marquardt(points, p, k, free_gap, free_screw);
    count_sides(fitted, gap_side, screw_side);
  }
  fit.gap_side_points = gap_side;
  fit.screw_side_points = screw_side;
  fit.phi_gap_fitted = free_gap && physical(fitted.phi_gap);
  fit.phi_screw_eta_fitted = free_screw && physical(fitted.phi_screw_eta);
  if (fit.phi_gap_fitted) fit.coefficients.phi_gap = fitted.phi_gap;
  if (fit.phi_screw_eta_fitted) fit.coefficients.phi_screw_eta = fitted.phi_screw_eta;
  if (!points.empty()) {
    const Parameters kept{fit.coefficients.phi_gap, fit.coefficients.phi_screw_eta};
    fit.rms_residual_g_s = std::sqrt(sum_of_squares(points, kept, k) / static_cast<double>(points.size()));
  }
  return fit;
}

}  // namespace afsd::feeder
