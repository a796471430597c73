#include "tools/plot/axis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace afsd::plot {

namespace {
constexpr int kTargetTicks = 6;
}  // namespace

double Axis::fraction(double v) const {
  return log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
}

Axis linear_axis(double lo, double hi, double pad_fraction) {
  if (lo == hi) {
    const double half = 0.5 * std::max(std::abs(lo), 1.0);
    lo -= half;
    hi += half;
  }
  const double pad = pad_fraction * (hi - lo);
  Axis a{lo - pad, hi + pad, false, {}, 0.0};
  // The {1, 2, 5} x 10^k step nearest (on a log scale) to the one that gives kTargetTicks ticks.
  const double raw = (a.hi - a.lo) / kTargetTicks;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  const double mantissa = raw / decade;
  a.step = decade * (mantissa < 1.5 ? 1.0 : mantissa < 3.0 ? 2.0 : mantissa < 7.0 ? 5.0 : 10.0);
  for (double k = std::ceil(a.lo / a.step); k * a.step <= a.hi; ++k) {
    a.ticks.push_back(std::abs(k) < 0.5 ? 0.0 : k * a.step);  // an exact zero: no "-0"
  }
  return a;
}

Axis log_axis(double lo, double hi) {
  if (lo == hi) {
    lo /= std::sqrt(10.0);
    hi *= std::sqrt(10.0);
  }
  const double pad = kPadFraction * (std::log10(hi) - std::log10(lo));
  Axis a{lo / std::pow(10.0, pad), hi * std::pow(10.0, pad), true, {}, 0.0};
  const int first = static_cast<int>(std::floor(std::log10(a.lo)));
  const int last = static_cast<int>(std::ceil(std::log10(a.hi)));
  const int decades = last - first;
  // 1-2-5 within a decade while that stays readable, else every n-th decade.
  const std::vector<double> mantissas = decades <= 3 ? std::vector<double>{1, 2, 5} : std::vector<double>{1};
  const int every = std::max(1, (decades + kTargetTicks) / (kTargetTicks + 1));
  for (int d = first; d <= last; d += every) {
    for (const double m : mantissas) {
      const double v = m * std::pow(10.0, d);
      if (v >= a.lo && v <= a.hi) a.ticks.push_back(v);
    }
  }
  return a;
}

std::string tick_label(const Axis& a, double v) {
  char text[32];
  if (a.log || std::abs(v) >= 1e6 || a.step < 1e-4) {
    std::snprintf(text, sizeof text, "%g", v);
  } else {
    const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(a.step) + 1e-9)));
    std::snprintf(text, sizeof text, "%.*f", decimals, v);
  }
  return text;
}

}  // namespace afsd::plot
