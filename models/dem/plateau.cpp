#include "models/dem/plateau.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace afsd::dem {

namespace {
bool agree(double a, double b, double tolerance_fraction, double floor) {
  return std::abs(a - b) <= tolerance_fraction * std::max({std::abs(a), std::abs(b), floor});
}
}  // namespace

bool plateau_means_agree(const PlateauMeans& earlier, const PlateauMeans& later, const PlateauTolerance& tolerance) {
  return std::abs(earlier.phi_cell1 - later.phi_cell1) <= tolerance.phi &&
         agree(earlier.mfr_g_s, later.mfr_g_s, tolerance.fraction, kMfrFloor_g_s) &&
         agree(earlier.base_force_ratio, later.base_force_ratio, tolerance.fraction, kBaseForceRatioFloor);
}

PlateauRule::PlateauRule(std::size_t window_samples, double sample_interval_s, PlateauTolerance tolerance)
    : window_(window_samples), interval_s_(sample_interval_s), tolerance_(tolerance) {
  if (window_samples < 1) throw std::invalid_argument("steady_window_s: must cover at least one probe sample");
  if (!(sample_interval_s > 0.0)) throw std::invalid_argument("sample_interval_s: must be > 0 s");
  if (!(tolerance.fraction > 0.0 && tolerance.fraction < 1.0)) {
    throw std::invalid_argument("steady_tolerance_fraction: must be in (0, 1)");
  }
  if (!(tolerance.phi > 0.0 && tolerance.phi < 0.1)) {
    throw std::invalid_argument("steady_phi_tolerance: must be in (0, 0.1)");
  }
}

PlateauMeans PlateauRule::means(std::size_t begin, std::size_t end) const {
  const double n = static_cast<double>(end - begin);
  PlateauMeans m;
  m.phi_cell1 = (phi_sum_[end] - phi_sum_[begin]) / n;
  m.base_force_ratio = (force_sum_[end] - force_sum_[begin]) / n;
  // Mass delivered from the end of sample begin - 1 to the end of sample end - 1.
  const double before_g = begin == 0 ? delivered_g_.front() : delivered_g_[begin - 1];
  const double span_s = (begin == 0 ? n - 1.0 : n) * interval_s_;
  m.mfr_g_s = span_s > 0.0 ? (delivered_g_[end - 1] - before_g) / span_s : 0.0;
  return m;
}

bool PlateauRule::add(double phi_cell1, double base_force_ratio, double delivered_g) {
  phi_sum_.push_back(phi_sum_.back() + phi_cell1);
  force_sum_.push_back(force_sum_.back() + base_force_ratio);
  delivered_g_.push_back(delivered_g);
  const std::size_t n = samples();
  // The earlier window needs a sample before it for its mass flow.
  if (n < 2 * window_ + 1) return false;
  return plateau_means_agree(means(n - 2 * window_, n - window_), means(n - window_, n), tolerance_);
}

}  // namespace afsd::dem
