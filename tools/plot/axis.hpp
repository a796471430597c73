// Linear and logarithmic chart axes: the value range, 1-2-5 ticks and their labels. Shared by
// afsd-plot and afsd-model's figures (tools/plot/feeder_figures.hpp).
#pragma once

#include <string>
#include <vector>

namespace afsd::plot {

struct Axis {
  double lo;
  double hi;
  bool log;
  std::vector<double> ticks;
  double step;  // linear tick spacing; sets the label decimals

  // Where v lies between lo (0) and hi (1), on the axis' scale.
  double fraction(double v) const;
};

// Room around the data so markers at the extremes are not cut by the frame.
inline constexpr double kPadFraction = 0.04;

// lo .. hi widened by pad_fraction of the span on each side; ticks every {1, 2, 5} x 10^k.
Axis linear_axis(double lo, double hi, double pad_fraction = kPadFraction);
Axis log_axis(double lo, double hi);

// A tick's text: as many decimals as the step needs ("%g" on a log axis).
std::string tick_label(const Axis& a, double v);

}  // namespace afsd::plot
