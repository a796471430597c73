#include "models/feeder/rf_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace afsd::feeder {

namespace {

// A threshold between two RF values, taken in log space where both are positive and finite.
double midpoint(double lower, double upper) {
  if (!std::isfinite(upper)) return lower > 0.0 ? 2.0 * lower : 1.0;
  if (lower <= 0.0) return upper / 2.0;
  return std::sqrt(lower * upper);
}

}  // namespace

RfCritFit fit_rf_crit(const FeederModel& model, const std::vector<JamObservation>& observations) {
  if (observations.empty()) throw std::invalid_argument("fit_rf_crit: no observations");

  std::vector<ClassifiedObservation> points;
  points.reserve(observations.size());
  for (std::size_t i = 0; i < observations.size(); ++i) {
    points.push_back({i, model.rf(observations[i].point), observations[i].jammed});
  }
  std::sort(points.begin(), points.end(),
            [](const ClassifiedObservation& a, const ClassifiedObservation& b) { return a.rf < b.rf; });

  // With the threshold just below points[k], points [0, k) are predicted free and [k, n) jammed.
  // errors(k) = jammed points below k + free points at or above k.
  const std::size_t n = points.size();
  std::size_t free_total = 0;
  for (const auto& p : points) free_total += p.jammed ? 0 : 1;

  std::size_t best_errors = std::numeric_limits<std::size_t>::max();
  double best_width = -1.0;
  double best_lower = 0.0;
  double best_upper = 0.0;
  std::size_t jammed_below = 0;
  std::size_t free_below = 0;
  for (std::size_t k = 0; k <= n; ++k) {
    // Only cut between distinct RF values: equal RF must land on the same side.
    const bool cut_allowed = k == 0 || k == n || points[k - 1].rf < points[k].rf;
    if (cut_allowed) {
      const std::size_t errors = jammed_below + (free_total - free_below);
      const double lower = k == 0 ? 0.0 : points[k - 1].rf;
      const double upper = k == n ? std::numeric_limits<double>::infinity() : points[k].rf;
      // An open-ended cut (all free or all jammed) loses ties to any cut between two points.
      const double width = (lower > 0.0 && std::isfinite(upper)) ? std::log(upper / lower) : -0.5;
      if (errors < best_errors || (errors == best_errors && width > best_width)) {
        best_errors = errors;
        best_width = width;
        best_lower = lower;
        best_upper = upper;
      }
    }
    if (k < n) {
      if (points[k].jammed) ++jammed_below;
      else ++free_below;
    }
  }

  RfCritFit fit;
  fit.rf_lower = best_lower;
  fit.rf_upper = best_upper;
  fit.rf_crit = midpoint(best_lower, best_upper);
  fit.total = n;
  for (const auto& p : points) {
    if ((p.rf > fit.rf_crit) != p.jammed) fit.misclassified.push_back(p);
  }
  std::sort(fit.misclassified.begin(), fit.misclassified.end(),
            [](const ClassifiedObservation& a, const ClassifiedObservation& b) { return a.index < b.index; });
  fit.confidence = static_cast<double>(n - fit.misclassified.size()) / static_cast<double>(n);
  return fit;
}

}  // namespace afsd::feeder
