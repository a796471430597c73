// Fitting RF_crit from labelled observations (paper section 3.1.3).
#include <gtest/gtest.h>

#include <random>

#include "models/feeder/rf_fit.hpp"
#include "tests/support/powders.hpp"

namespace afsd::feeder {
namespace {

const FeederModel kModelA = test::shipped_model("A");

std::vector<JamObservation> generated(double rf_crit, std::size_t flip_every, std::vector<std::size_t>* flipped) {
  std::vector<JamObservation> rows;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u_dist(1.0, 20.0);
  std::uniform_real_distribution<double> omega_dist(10.0, 120.0);
  std::uniform_real_distribution<double> gap_dist(1.5, 3.5);
  for (std::size_t i = 0; i < 200; ++i) {
    JamObservation o;
    o.point = {u_dist(rng), omega_dist(rng), gap_dist(rng)};
    o.jammed = kModelA.rf(o.point) > rf_crit;
    // Flip only points well away from the boundary, so the truth stays the unique best threshold.
    const double rf = kModelA.rf(o.point);
    if (flip_every > 0 && i % flip_every == 0 && (rf > 2.0 * rf_crit || rf < 0.5 * rf_crit)) {
      o.jammed = !o.jammed;
      flipped->push_back(i);
    }
    rows.push_back(o);
  }
  return rows;
}

TEST(RfCritFit, RecoversKnownCriticalRatioDespiteFlippedPoints) {
  std::vector<std::size_t> flipped;
  const auto rows = generated(8.8, 15, &flipped);
  ASSERT_GE(flipped.size(), 5u);
  const RfCritFit fit = fit_rf_crit(kModelA, rows);
  EXPECT_LE(fit.rf_lower, 8.8);
  EXPECT_GE(fit.rf_upper, 8.8);
  EXPECT_NEAR(fit.rf_crit, 8.8, 0.6);
  ASSERT_EQ(fit.misclassified.size(), flipped.size());
  for (std::size_t i = 0; i < flipped.size(); ++i) EXPECT_EQ(fit.misclassified[i].index, flipped[i]);
  EXPECT_NEAR(fit.confidence, 1.0 - static_cast<double>(flipped.size()) / 200.0, 1e-12);
}

TEST(RfCritFit, ConfidenceAsThePaperReportsIt) {
  // 70 points, 4 on the wrong side -> 94.3 % (paper, powder A).
  std::vector<JamObservation> rows;
  for (int i = 0; i < 70; ++i) {
    const double omega = 5.0 + 3.0 * i;  // RF spans both sides of the boundary
    JamObservation o{{10.0, omega, 3.0}, kModelA.rf({10.0, omega, 3.0}) > 5.0};
    if (i == 0 || i == 1 || i == 68 || i == 69) o.jammed = !o.jammed;
    rows.push_back(o);
  }
  const RfCritFit fit = fit_rf_crit(kModelA, rows);
  EXPECT_EQ(fit.misclassified.size(), 4u);
  EXPECT_NEAR(100.0 * fit.confidence, 94.3, 0.05);
}

TEST(RfCritFit, PerfectlySeparableDataHasFullConfidenceAndThresholdBetweenClasses) {
  std::vector<JamObservation> rows{{{10.0, 30.0, 3.0}, false}, {{10.0, 100.0, 3.0}, true}};
  const RfCritFit fit = fit_rf_crit(kModelA, rows);
  EXPECT_DOUBLE_EQ(fit.confidence, 1.0);
  EXPECT_GT(fit.rf_crit, kModelA.rf({10.0, 30.0, 3.0}));
  EXPECT_LT(fit.rf_crit, kModelA.rf({10.0, 100.0, 3.0}));
}

TEST(RfCritFit, EmptyInputIsAnError) { EXPECT_THROW(fit_rf_crit(kModelA, {}), std::invalid_argument); }

}  // namespace
}  // namespace afsd::feeder
