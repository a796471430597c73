// When a feeder run has reached its plateau (docs/dem-twin.md, "Runs to a plateau").
//
// The rule: split the last 2 w samples into two windows of w samples; the run is steady when
// - cell I's packing fraction means differ by at most `phi` (absolute: packing always lies near
//   0.5-0.7, where a relative tolerance would let a bed compact by 0.03 a window), and
// - the mass flow rates (delivered mass over each window) and the mean base forces over the bed
//   weight differ by at most fraction * max(|a|, |b|, floor). The floors (kMfrFloor_g_s,
//   kBaseForceRatioFloor) keep a quantity near zero from having to settle to a fraction of itself: a
//   jammed outlet's trickle of 0.01 g/s need not be steady to 5 % of 0.01 g/s.
#pragma once

#include <cstddef>
#include <vector>

namespace afsd::dem {

struct PlateauMeans {
  double phi_cell1 = 0.0;
  double mfr_g_s = 0.0;
  double base_force_ratio = 0.0;
};

struct PlateauTolerance {
  double fraction = 0.05;  // mass flow and base force, relative
  double phi = 0.005;      // cell I packing fraction, absolute
};

inline constexpr double kMfrFloor_g_s = 0.1;
inline constexpr double kBaseForceRatioFloor = 1.0;

// The comparison of two windows' means, alone.
bool plateau_means_agree(const PlateauMeans& earlier, const PlateauMeans& later, const PlateauTolerance& tolerance);

class PlateauRule {
 public:
  // window_samples >= 1 samples of sample_interval_s each; throws std::invalid_argument naming the
  // setting otherwise.
  PlateauRule(std::size_t window_samples, double sample_interval_s, PlateauTolerance tolerance);

  // One sample of the measured span (after the transient): delivered_g is the cumulative delivered
  // mass. Returns whether the last two windows now agree.
  bool add(double phi_cell1, double base_force_ratio, double delivered_g);

  std::size_t samples() const { return phi_sum_.size() - 1; }
  std::size_t window_samples() const { return window_; }
  // Means over samples [begin, end) (end - begin >= 1; mfr needs begin >= 1 or uses the first sample as origin).
  PlateauMeans means(std::size_t begin, std::size_t end) const;

 private:
  std::size_t window_;
  double interval_s_;
  PlateauTolerance tolerance_;
  std::vector<double> phi_sum_{0.0}, force_sum_{0.0}, delivered_g_;  // prefix sums; delivered by sample
};

}  // namespace afsd::dem
