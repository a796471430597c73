#include "models/dem/size_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/dem/vec3.hpp"

namespace afsd::dem {

namespace {

// Inverse of the standard normal CDF (Acklam's rational approximation, relative error < 1.2e-9).
double inverse_normal_cdf(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double p_low = 0.02425;
  if (p < p_low) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - p_low) return -inverse_normal_cdf(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

}  // namespace

SizeDistribution::SizeDistribution(std::vector<SizeClass> classes) : classes_(std::move(classes)) {
  if (classes_.empty()) throw std::invalid_argument("size distribution: no classes");
  std::sort(classes_.begin(), classes_.end(),
            [](const SizeClass& a, const SizeClass& b) { return a.diameter_m < b.diameter_m; });
  double mass_sum = 0.0;
  for (const auto& c : classes_) {
    if (!(c.diameter_m > 0.0) || !(c.mass_fraction >= 0.0)) {
      throw std::invalid_argument("size distribution: diameters must be > 0 and mass fractions >= 0");
    }
    mass_sum += c.mass_fraction;
  }
  if (!(mass_sum > 0.0)) throw std::invalid_argument("size distribution: mass fractions sum to 0");
  double number_sum = 0.0;
  for (auto& c : classes_) {
    c.mass_fraction /= mass_sum;
    number_sum += c.mass_fraction / (c.diameter_m * c.diameter_m * c.diameter_m);
    cumulative_number_.push_back(number_sum);
  }
  for (double& v : cumulative_number_) v /= number_sum;
}

SizeDistribution SizeDistribution::mono(double diameter_m) { return SizeDistribution({{diameter_m, 1.0}}); }

SizeDistribution SizeDistribution::powder_a() { return from_quantiles(0.82e-3, 0.91e-3, 1.02e-3); }

SizeDistribution SizeDistribution::from_quantiles(double d10_m, double d50_m, double d90_m) {
  if (!(d10_m > 0.0 && d10_m <= d50_m && d50_m <= d90_m)) {
    throw std::invalid_argument("size distribution: need 0 < d10 <= d50 <= d90");
  }
  const double z90 = inverse_normal_cdf(0.9);
  const double sigma_low = std::log(d50_m / d10_m) / z90;
  const double sigma_high = std::log(d90_m / d50_m) / z90;
  std::vector<SizeClass> classes;
  for (int k = 0; k < 10; ++k) {
    const double z = inverse_normal_cdf(0.05 + 0.1 * k);
    classes.push_back({d50_m * std::exp(z * (z < 0 ? sigma_low : sigma_high)), 0.1});
  }
  return SizeDistribution(std::move(classes));
}

double SizeDistribution::max_diameter_m() const { return classes_.back().diameter_m; }

double SizeDistribution::mean_particle_volume_m3() const {
  double fraction_per_volume = 0.0;
  for (const auto& c : classes_)
    fraction_per_volume += c.mass_fraction / (kPi / 6.0 * c.diameter_m * c.diameter_m * c.diameter_m);
  return 1.0 / fraction_per_volume;
}
double SizeDistribution::min_diameter_m() const { return classes_.front().diameter_m; }

double SizeDistribution::sample_diameter_m(Rng& rng) const {
  const double u = rng.uniform();
  for (std::size_t k = 0; k < classes_.size(); ++k) {
    if (u < cumulative_number_[k]) return classes_[k].diameter_m;
  }
  return classes_.back().diameter_m;
}

double SizeDistribution::mass_quantile_m(double fraction) const {
  // Each class's mass is spread evenly around its diameter: the cumulative mass reaches the middle of
  // class k at its diameter.
  double below = 0.0;
  double prev_d = classes_.front().diameter_m, prev_cum = 0.5 * classes_.front().mass_fraction;
  if (fraction <= prev_cum) return prev_d;
  for (std::size_t k = 1; k < classes_.size(); ++k) {
    below += classes_[k - 1].mass_fraction;
    const double cum = below + 0.5 * classes_[k].mass_fraction;
    if (fraction <= cum) {
      return prev_d + (classes_[k].diameter_m - prev_d) * (fraction - prev_cum) / (cum - prev_cum);
    }
    prev_d = classes_[k].diameter_m;
    prev_cum = cum;
  }
  return classes_.back().diameter_m;
}

}  // namespace afsd::dem
