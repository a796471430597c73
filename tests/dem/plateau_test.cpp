// The plateau rule on synthetic series: it stops a run that has settled and runs on one that has not.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "models/dem/plateau.hpp"

namespace {

using afsd::dem::plateau_means_agree;
using afsd::dem::PlateauMeans;
using afsd::dem::PlateauRule;
using afsd::dem::PlateauTolerance;

constexpr double kInterval_s = 1e-3;

// Feeds n samples of phi(t), force ratio f(t), mfr(t) g/s; returns the first sample at which the rule
// reported steady (0: never).
template <class Phi, class Force, class Mfr>
std::size_t first_steady(PlateauRule& rule, std::size_t n, Phi phi, Force force, Mfr mfr) {
  double delivered_g = 0.0;
  for (std::size_t k = 1; k <= n; ++k) {
    const double t = static_cast<double>(k) * kInterval_s;
    delivered_g += mfr(t) * kInterval_s;
    if (rule.add(phi(t), force(t), delivered_g)) return k;
  }
  return 0;
}

TEST(Plateau, ASettledSeriesStopsOnceTwoWindowsAreIn) {
  PlateauRule rule(100, kInterval_s, {0.05, 0.005});
  const std::size_t at = first_steady(
      rule, 1000, [](double) { return 0.55; }, [](double t) { return 2.0 + 0.01 * std::sin(900.0 * t); },
      [](double) { return 1.2; });
  EXPECT_EQ(at, 201u);  // two windows of 100 and one sample before them for the first window's flow
}

TEST(Plateau, AStillCompactingSeriesRunsOn) {
  PlateauRule rule(100, kInterval_s, {0.05, 0.005});
  // Cell I packing rising 0.45 -> 0.65 with a 0.5 s time constant: the means of the windows ending
  // at t - 0.1 and t differ by 0.2 (1 - exp(-0.2)) exp(-(t - 0.15) / 0.5), below 0.005 from 1.14 s.
  auto phi = [](double t) { return 0.45 + 0.2 * (1.0 - std::exp(-t / 0.5)); };
  const std::size_t at = first_steady(
      rule, 3000, phi, [](double) { return 3.0; }, [](double) { return 1.0; });
  EXPECT_GT(at, 1130u);
  EXPECT_LT(at, 1150u);
  PlateauRule never(100, kInterval_s, {0.05, 0.005});
  // A base force doubling every 0.5 s never settles.
  EXPECT_EQ(first_steady(
                never, 3000, [](double) { return 0.5; }, [](double t) { return std::exp2(t / 0.5); },
                [](double) { return 1.0; }),
            0u);
}

TEST(Plateau, AMassFlowStillRisingRunsOn) {
  PlateauRule rule(100, kInterval_s, {0.05, 0.005});
  // The flow ramps from 0 to 2 g/s over 1 s (the deposited layer reaching the removal line).
  const std::size_t at = first_steady(
      rule, 1500, [](double) { return 0.5; }, [](double) { return 1.0; },
      [](double t) { return 2.0 * std::min(1.0, t); });
  EXPECT_GT(at, 1000u);
  EXPECT_NEAR(rule.means(at - 100, at).mfr_g_s, 2.0, 0.02);
}

TEST(Plateau, FloorsKeepATrickleFromHavingToSettleToItself) {
  // 0.01 against 0.02 g/s differ by 50 %, but by 10 % of the 0.1 g/s floor: agree at 10 %.
  const PlateauTolerance ten_percent{0.1, 0.005};
  EXPECT_TRUE(plateau_means_agree({0.6, 0.01, 50.0}, {0.6, 0.02, 50.0}, ten_percent));
  EXPECT_FALSE(plateau_means_agree({0.6, 0.01, 50.0}, {0.6, 0.05, 50.0}, ten_percent));
  // Packing: absolute.
  EXPECT_FALSE(plateau_means_agree({0.600, 1.0, 2.0}, {0.606, 1.0, 2.0}, ten_percent));
  EXPECT_TRUE(plateau_means_agree({0.600, 1.0, 2.0}, {0.604, 1.0, 2.0}, ten_percent));
  // Base force: relative, floored at one bed weight.
  EXPECT_FALSE(plateau_means_agree({0.6, 1.0, 20.0}, {0.6, 1.0, 23.0}, ten_percent));
  EXPECT_TRUE(plateau_means_agree({0.6, 1.0, 0.1}, {0.6, 1.0, 0.15}, ten_percent));
}

TEST(Plateau, BadRulesAreRefusedNamingTheField) {
  EXPECT_THROW(PlateauRule(0, kInterval_s, {}), std::invalid_argument);
  EXPECT_THROW(PlateauRule(10, kInterval_s, {0.05, 0.0}), std::invalid_argument);
  try {
    PlateauRule(10, kInterval_s, {1.5, 0.005});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("steady_tolerance_fraction"), std::string::npos);
  }
}

}  // namespace
