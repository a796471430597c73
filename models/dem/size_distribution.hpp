// Discrete particle size distributions by mass, as the paper's Fig. 5(a) uses for powder A.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace afsd::dem {

struct SizeClass {
  double diameter_m;
  double mass_fraction;  // of the total mass; the fractions of a distribution sum to 1
};

// Deterministic random numbers: the standard fixes mt19937_64's sequence, but not the distributions,
// so the conversion to [0, 1) is done here.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 engine_;
};

class SizeDistribution {
 public:
  explicit SizeDistribution(std::vector<SizeClass> classes);
  // A single size.
  static SizeDistribution mono(double diameter_m);
  // Powder A (Table 1: D10 0.82, D50 0.91, D90 1.02 mm): ten classes of 10 % of the mass each, at the
  // 5 %, 15 %, ..., 95 % mass quantiles of a log-normal split at the median (one width fitted to
  // D10/D50, the other to D50/D90). The paper's exact class table (Fig. 5a) is not in the text.
  static SizeDistribution powder_a();
  // The same construction for any powder's D10, D50, D90 (Table 1's columns).
  static SizeDistribution from_quantiles(double d10_m, double d50_m, double d90_m);

  const std::vector<SizeClass>& classes() const { return classes_; }
  double max_diameter_m() const;
  double min_diameter_m() const;
  // A diameter drawn so that the drawn particles' mass follows the mass fractions (number frequency
  // of a class is its mass fraction over d^3).
  double sample_diameter_m(Rng& rng) const;
  // The diameter below which `fraction` of the mass lies, interpolated linearly in the cumulative
  // mass between class diameters (reported next to D10/D50/D90 of Table 1).
  double mass_quantile_m(double fraction) const;
  // The mean volume of a particle drawn by sample_diameter_m: 1 / sum(f_i / v_i) over the classes'
  // mass fractions f_i and volumes v_i (a number-weighted mean), m^3.
  double mean_particle_volume_m3() const;

 private:
  std::vector<SizeClass> classes_;
  std::vector<double> cumulative_number_;
};

}  // namespace afsd::dem
