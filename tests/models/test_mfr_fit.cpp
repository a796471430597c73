// Refitting the MFR branch coefficients (models/feeder/mfr_fit.hpp) from generated observations: the
// fit must recover the coefficients the data were made with.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "models/feeder/mfr_fit.hpp"

namespace afsd::feeder {
namespace {

const PowderPhysics kPowderA{2700.0, 0.91, 5.0};
const MfrCoefficients kShipped{0.55, 0.243, 0.3};
const MfrCoefficients kTruth{0.47, 0.31, 0.3};

// MFR of the true model over a grid of U, omega and gap that spans both sides of the knee; with
// `noise` > 0 each value is scaled by (1 + N(0, noise)).
std::vector<MfrObservation> generated(double omega_max_rpm, double noise) {
  const FeederModel truth(ScrewGeometry{}, kPowderA, kTruth);
  std::mt19937 rng(7);
  std::normal_distribution<double> scatter(0.0, noise > 0.0 ? noise : 1.0);
  std::vector<MfrObservation> rows;
  for (const double u : {5.0, 10.0, 20.0}) {
    for (const double gap : {2.0, 3.0}) {
      for (double omega = 5.0; omega <= omega_max_rpm; omega += 5.0) {
        const OperatingPoint op{u, omega, gap};
        const double mfr = truth.mfr_g_s(op) * (noise > 0.0 ? 1.0 + scatter(rng) : 1.0);
        rows.push_back({op, mfr});
      }
    }
  }
  return rows;
}

TEST(MfrFit, RecoversBothCoefficientsFromExactData) {
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const MfrFit fit = fit_mfr_coefficients(start, generated(120.0, 0.0));
  ASSERT_TRUE(fit.phi_gap_fitted);
  ASSERT_TRUE(fit.phi_screw_eta_fitted);
  EXPECT_NEAR(fit.coefficients.phi_gap, kTruth.phi_gap, 1e-9);
  EXPECT_NEAR(fit.coefficients.phi_screw_eta, kTruth.phi_screw_eta, 1e-9);
  EXPECT_EQ(fit.coefficients.knee_smoothing, kShipped.knee_smoothing);
  EXPECT_GT(fit.gap_side_points, 0u);
  EXPECT_GT(fit.screw_side_points, 0u);
  EXPECT_EQ(fit.used_points, fit.gap_side_points + fit.screw_side_points);
  EXPECT_LT(fit.rms_residual_g_s, 1e-9);
}

TEST(MfrFit, RecoversCoefficientsWithinTwoPercentFromNoisyData) {
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const MfrFit fit = fit_mfr_coefficients(start, generated(120.0, 0.02));
  EXPECT_NEAR(fit.coefficients.phi_gap / kTruth.phi_gap, 1.0, 0.02);
  EXPECT_NEAR(fit.coefficients.phi_screw_eta / kTruth.phi_screw_eta, 1.0, 0.02);
  EXPECT_GT(fit.rms_residual_g_s, 0.0);
}

TEST(MfrFit, BranchWithoutPointsOnItsSideKeepsItsOldValue) {
  // Slow screw only: every point lies below the knee (the gap branch), so phi_s eta_s stays.
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  std::vector<MfrObservation> slow;
  const FeederModel truth(ScrewGeometry{}, kPowderA, kTruth);
  for (const double u : {10.0, 20.0}) {
    for (const double omega : {1.0, 2.0, 3.0}) slow.push_back({{u, omega, 3.0}, truth.mfr_g_s({u, omega, 3.0})});
  }
  const MfrFit fit = fit_mfr_coefficients(start, slow);
  EXPECT_TRUE(fit.phi_gap_fitted);
  EXPECT_FALSE(fit.phi_screw_eta_fitted);
  EXPECT_EQ(fit.screw_side_points, 0u);
  EXPECT_EQ(fit.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
  // The smooth knee couples the branches a little, so the gap coefficient is close, not exact.
  EXPECT_NEAR(fit.coefficients.phi_gap, kTruth.phi_gap, 0.01);
}

// The sum of squares of `model`'s MFR against the observations.
double sum_of_squares(const FeederModel& model, const std::vector<MfrObservation>& rows) {
  double sse = 0.0;
  for (const MfrObservation& o : rows) sse += std::pow(model.mfr_g_s(o.point) - o.mfr_g_s, 2);
  return sse;
}

TEST(MfrFit, ACoefficientReportedFittedIsAMinimumAndTheOtherKeepsItsValue) {
  // The DEM's powder A points at gap 3 mm below the model's jam boundary (docs/dem-feeder-validation.md,
  // the knee runs): flat to 90 rpm, a rise at 120 rpm at U 20. Fitting both coefficients moves every
  // point to the gap side; holding phi_s eta_s moves two back: the sides cycle, and only phi_gap is
  // fitted.
  const std::vector<MfrObservation> dem{
      {{10.0, 10.0, 3.0}, 0.979}, {{10.0, 30.0, 3.0}, 0.949}, {{10.0, 60.0, 3.0}, 1.018},
      {{20.0, 10.0, 3.0}, 1.821}, {{20.0, 30.0, 3.0}, 1.841}, {{20.0, 60.0, 3.0}, 1.767},
      {{20.0, 90.0, 3.0}, 1.763}, {{20.0, 120.0, 3.0}, 2.019}};
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const MfrFit fit = fit_mfr_coefficients(start, dem);
  ASSERT_TRUE(fit.phi_gap_fitted);
  EXPECT_FALSE(fit.phi_screw_eta_fitted);
  EXPECT_EQ(fit.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
  // phi_gap minimises the sum of squares with phi_s eta_s held: the central difference vanishes.
  const double h = 1e-6;
  MfrCoefficients up = fit.coefficients, down = fit.coefficients;
  up.phi_gap += h;
  down.phi_gap -= h;
  const double slope = (sum_of_squares(FeederModel(ScrewGeometry{}, kPowderA, up), dem) -
                        sum_of_squares(FeederModel(ScrewGeometry{}, kPowderA, down), dem)) / (2.0 * h);
  const double sse = sum_of_squares(FeederModel(ScrewGeometry{}, kPowderA, fit.coefficients), dem);
  EXPECT_LT(std::abs(slope) * fit.coefficients.phi_gap, 1e-6 * sse);
  EXPECT_NEAR(fit.rms_residual_g_s, std::sqrt(sse / static_cast<double>(dem.size())), 1e-12);
}

TEST(MfrFit, PointsWithoutInformationChangeNothing) {
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const std::vector<MfrObservation> none{{{20.0, 100.0, 0.5}, 3.0},   // gap below the particle size
                                         {{0.0, 0.0, 3.0}, 0.0},      // nothing moves
                                         {{20.0, 100.0, 3.0}, -1.0}};  // not a flow
  const MfrFit fit = fit_mfr_coefficients(start, none);
  EXPECT_EQ(fit.used_points, 0u);
  EXPECT_FALSE(fit.phi_gap_fitted);
  EXPECT_FALSE(fit.phi_screw_eta_fitted);
  EXPECT_EQ(fit.coefficients.phi_gap, kShipped.phi_gap);
  EXPECT_EQ(fit.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
}

TEST(MfrFit, UnphysicalFitIsRefusedForThatBranch) {
  // Flows far above anything a packing fraction <= 1 can give on the screw side.
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  std::vector<MfrObservation> rows;
  for (const double omega : {80.0, 100.0, 120.0}) rows.push_back({{5.0, omega, 3.0}, 1000.0 * omega});
  const MfrFit fit = fit_mfr_coefficients(start, rows);
  EXPECT_FALSE(fit.phi_screw_eta_fitted);
  EXPECT_EQ(fit.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
}

}  // namespace
}  // namespace afsd::feeder
