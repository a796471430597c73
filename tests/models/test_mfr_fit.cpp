// Refitting the MFR branch coefficients (models/feeder/mfr_fit.hpp) from generated observations: the
// fit must recover the coefficients the data were made with, put the knee where the data put it,
// report standard errors that are the spread of its estimates, and refuse a coefficient that too few
// points or a change within its standard error would set.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "models/feeder/mfr_fit.hpp"
#include "tests/support/powders.hpp"

namespace afsd::feeder {
namespace {

const PowderPhysics kPowderA = test::shipped_powder("A").physics;
const MfrCoefficients kShipped = test::shipped_powder("A").mfr;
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
  ASSERT_TRUE(fit.phi_gap.fitted());
  ASSERT_TRUE(fit.phi_screw_eta.fitted());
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
  EXPECT_TRUE(fit.phi_gap.fitted());
  EXPECT_FALSE(fit.phi_screw_eta.fitted());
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
  // point to the gap side: the screw branch has no points, phi_s eta_s is held and phi_gap fitted alone.
  const std::vector<MfrObservation> dem{
      {{10.0, 10.0, 3.0}, 0.979}, {{10.0, 30.0, 3.0}, 0.949}, {{10.0, 60.0, 3.0}, 1.018}, {{20.0, 10.0, 3.0}, 1.821},
      {{20.0, 30.0, 3.0}, 1.841}, {{20.0, 60.0, 3.0}, 1.767}, {{20.0, 90.0, 3.0}, 1.763}, {{20.0, 120.0, 3.0}, 2.019}};
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const MfrFit fit = fit_mfr_coefficients(start, dem);
  ASSERT_TRUE(fit.phi_gap.fitted());
  EXPECT_EQ(fit.phi_screw_eta.verdict, CoefficientVerdict::kTooFewPoints);
  EXPECT_EQ(fit.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
  // phi_gap minimises the sum of squares with phi_s eta_s held: the central difference vanishes.
  const double h = 1e-6;
  MfrCoefficients up = fit.coefficients, down = fit.coefficients;
  up.phi_gap += h;
  down.phi_gap -= h;
  const double slope = (sum_of_squares(FeederModel(ScrewGeometry{}, kPowderA, up), dem) -
                        sum_of_squares(FeederModel(ScrewGeometry{}, kPowderA, down), dem)) /
                       (2.0 * h);
  const double sse = sum_of_squares(FeederModel(ScrewGeometry{}, kPowderA, fit.coefficients), dem);
  EXPECT_LT(std::abs(slope) * fit.coefficients.phi_gap, 1e-6 * sse);
  EXPECT_NEAR(fit.rms_residual_g_s, std::sqrt(sse / static_cast<double>(dem.size())), 1e-12);
}

TEST(MfrFit, PointsWithoutInformationChangeNothing) {
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const std::vector<MfrObservation> none{{{20.0, 100.0, 0.5}, 3.0},    // gap below the particle size
                                         {{0.0, 0.0, 3.0}, 0.0},       // nothing moves
                                         {{20.0, 100.0, 3.0}, -1.0}};  // not a flow
  const MfrFit fit = fit_mfr_coefficients(start, none);
  EXPECT_EQ(fit.used_points, 0u);
  EXPECT_FALSE(fit.phi_gap.fitted());
  EXPECT_FALSE(fit.phi_screw_eta.fitted());
  EXPECT_EQ(fit.coefficients.phi_gap, kShipped.phi_gap);
  EXPECT_EQ(fit.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
}

TEST(MfrFit, UnphysicalFitIsRefusedForThatBranch) {
  // Flows far above anything a packing fraction <= 1 can give on the screw side.
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  std::vector<MfrObservation> rows;
  for (const double omega : {80.0, 100.0, 120.0}) rows.push_back({{5.0, omega, 3.0}, 1000.0 * omega});
  const MfrFit fit = fit_mfr_coefficients(start, rows);
  EXPECT_EQ(fit.phi_screw_eta.verdict, CoefficientVerdict::kUnphysical);
  EXPECT_GT(fit.phi_screw_eta.proposed, kMaxMfrCoefficient);
  EXPECT_EQ(fit.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
  EXPECT_NE(describe(fit.phi_screw_eta, 3).find("lies outside (0, 1]"), std::string::npos)
      << describe(fit.phi_screw_eta, 3);
}

TEST(MfrFit, TheKneeIsWhereTheDataPutItNotWhereThePresentModelHasIt) {
  // Data with a high gap branch and a flat screw: the knee at U 10 lies near 84 rpm, the present
  // model's at 36 rpm. The points between the two knees lie on the screw side for the present model
  // and on the gap side for the data; the joint fit moves the knee there.
  const MfrCoefficients truth{0.79, 0.149, 0.3};
  const FeederModel data(ScrewGeometry{}, kPowderA, truth);
  std::vector<MfrObservation> rows;
  for (const double u : {10.0, 20.0}) {
    for (double omega = 10.0; omega <= 180.0; omega += 10.0)
      rows.push_back({{u, omega, 3.0}, data.mfr_g_s({u, omega, 3.0})});
  }
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const MfrFit fit = fit_mfr_coefficients(start, rows);
  ASSERT_TRUE(fit.phi_gap.fitted());
  ASSERT_TRUE(fit.phi_screw_eta.fitted());
  const FeederModel fitted(ScrewGeometry{}, kPowderA, fit.coefficients);
  EXPECT_NEAR(fitted.omega_knee_rpm(10.0, 3.0), data.omega_knee_rpm(10.0, 3.0), 1e-6);
  EXPECT_NEAR(fitted.omega_knee_rpm(20.0, 3.0), data.omega_knee_rpm(20.0, 3.0), 1e-6);
  EXPECT_LT(start.omega_knee_rpm(10.0, 3.0), 40.0);
  EXPECT_GT(fitted.omega_knee_rpm(10.0, 3.0), 80.0);
}

// Exact data of kTruth at U 20 (knee 48 rpm) and U 10 (knee 24 rpm) below their knees, and
// `screw_points` points at U 5 far above its knee (12 rpm): the screw branch has exactly that many.
std::vector<MfrObservation> with_screw_points(int screw_points) {
  const FeederModel truth(ScrewGeometry{}, kPowderA, kTruth);
  std::vector<MfrObservation> rows;
  for (const OperatingPoint op : {OperatingPoint{20.0, 2.0, 3.0}, OperatingPoint{20.0, 5.0, 3.0},
                                  OperatingPoint{20.0, 10.0, 3.0}, OperatingPoint{10.0, 2.0, 3.0}}) {
    rows.push_back({op, truth.mfr_g_s(op)});
  }
  for (int i = 0; i < screw_points; ++i) {
    const OperatingPoint op{5.0, 60.0 + 20.0 * i, 3.0};
    rows.push_back({op, truth.mfr_g_s(op)});
  }
  return rows;
}

TEST(MfrFit, ABranchIsRefittedOnlyFromTheMinimumOfPointsOnIt) {
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const MfrFit two = fit_mfr_coefficients(start, with_screw_points(2), {3});
  EXPECT_EQ(two.phi_screw_eta.verdict, CoefficientVerdict::kTooFewPoints);
  EXPECT_EQ(two.phi_screw_eta.branch_points, 2u);
  EXPECT_EQ(two.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
  EXPECT_TRUE(std::isnan(two.phi_screw_eta.std_error));
  EXPECT_EQ(describe(two.phi_screw_eta, 3), "0.243 kept (2 points on its branch, 3 needed)");
  EXPECT_TRUE(two.phi_gap.fitted());  // four points on its branch

  const MfrFit three = fit_mfr_coefficients(start, with_screw_points(3), {3});
  ASSERT_TRUE(three.phi_screw_eta.fitted());
  EXPECT_EQ(three.phi_screw_eta.branch_points, 3u);
  EXPECT_NEAR(three.coefficients.phi_screw_eta, kTruth.phi_screw_eta, 1e-9);
  EXPECT_NEAR(three.coefficients.phi_gap, kTruth.phi_gap, 1e-9);

  // The same two points are enough where the setting asks for two.
  EXPECT_TRUE(fit_mfr_coefficients(start, with_screw_points(2), {2}).phi_screw_eta.fitted());
}

TEST(MfrFit, OnePointNeverChangesACoefficientWhateverTheMinimum) {
  // One point fixes one combination of two coefficients, and has no residual to measure an error
  // with: even at min_points_per_branch 1 its coefficient has no standard error and is kept.
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const std::vector<MfrObservation> one{{{10.0, 50.0, 3.0}, 0.971}};
  for (const std::size_t min_points : {1u, 3u}) {
    const MfrFit fit = fit_mfr_coefficients(start, one, {min_points});
    EXPECT_EQ(fit.coefficients.phi_gap, kShipped.phi_gap) << min_points;
    EXPECT_EQ(fit.coefficients.phi_screw_eta, kShipped.phi_screw_eta) << min_points;
    EXPECT_FALSE(fit.phi_gap.fitted());
    EXPECT_FALSE(fit.phi_screw_eta.fitted());
  }
  const MfrFit lax = fit_mfr_coefficients(start, one, {1});
  const CoefficientFit& judged = lax.phi_gap.branch_points == 1 ? lax.phi_gap : lax.phi_screw_eta;
  EXPECT_EQ(judged.verdict, CoefficientVerdict::kUndetermined);
  EXPECT_NE(describe(judged, 1).find("has no standard error"), std::string::npos) << describe(judged, 1);
}

// The standard errors, recomputed here from a finite-difference Jacobian: s^2 (J^T J)^-1.
TEST(MfrFit, StandardErrorsAreTheCovarianceOfTheFit) {
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  const auto rows = generated(120.0, 0.03);
  const MfrFit fit = fit_mfr_coefficients(start, rows);
  ASSERT_TRUE(fit.phi_gap.fitted());
  ASSERT_TRUE(fit.phi_screw_eta.fitted());
  const double h = 1e-7;
  double gg = 0.0, gs = 0.0, ss = 0.0;
  auto at = [&](double dg, double ds, const OperatingPoint& op) {
    MfrCoefficients c = fit.coefficients;
    c.phi_gap += dg;
    c.phi_screw_eta += ds;
    return FeederModel(ScrewGeometry{}, kPowderA, c).mfr_g_s(op);
  };
  for (const MfrObservation& o : rows) {
    const double jg = (at(h, 0.0, o.point) - at(-h, 0.0, o.point)) / (2.0 * h);
    const double js = (at(0.0, h, o.point) - at(0.0, -h, o.point)) / (2.0 * h);
    gg += jg * jg;
    gs += jg * js;
    ss += js * js;
  }
  const double s2 = sum_of_squares(FeederModel(ScrewGeometry{}, kPowderA, fit.coefficients), rows) /
                    static_cast<double>(rows.size() - 2);
  const double det = gg * ss - gs * gs;
  EXPECT_NEAR(fit.phi_gap.std_error / std::sqrt(s2 * ss / det), 1.0, 1e-4);
  EXPECT_NEAR(fit.phi_screw_eta.std_error / std::sqrt(s2 * gg / det), 1.0, 1e-4);
}

TEST(MfrFit, StandardErrorsAreTheSpreadOfTheEstimates) {
  // 300 noisy data sets of the same points: the scatter of the fitted coefficients is what one
  // fit's standard error says it is.
  const FeederModel truth(ScrewGeometry{}, kPowderA, kTruth);
  const FeederModel start(ScrewGeometry{}, kPowderA, kShipped);
  std::mt19937 rng(11);
  std::normal_distribution<double> scatter(0.0, 0.02);  // g/s, additive
  constexpr int kSets = 300;
  double sum_g = 0.0, sum2_g = 0.0, sum_s = 0.0, sum2_s = 0.0, se_g = 0.0, se_s = 0.0;
  for (int set = 0; set < kSets; ++set) {
    std::vector<MfrObservation> rows;
    for (const double u : {10.0, 20.0}) {
      for (double omega = 10.0; omega <= 120.0; omega += 10.0) {
        rows.push_back({{u, omega, 3.0}, truth.mfr_g_s({u, omega, 3.0}) + scatter(rng)});
      }
    }
    const MfrFit fit = fit_mfr_coefficients(start, rows);
    ASSERT_TRUE(fit.phi_gap.fitted() && fit.phi_screw_eta.fitted()) << set;
    sum_g += fit.coefficients.phi_gap;
    sum2_g += fit.coefficients.phi_gap * fit.coefficients.phi_gap;
    sum_s += fit.coefficients.phi_screw_eta;
    sum2_s += fit.coefficients.phi_screw_eta * fit.coefficients.phi_screw_eta;
    se_g += fit.phi_gap.std_error / kSets;
    se_s += fit.phi_screw_eta.std_error / kSets;
  }
  const double spread_g = std::sqrt(sum2_g / kSets - std::pow(sum_g / kSets, 2));
  const double spread_s = std::sqrt(sum2_s / kSets - std::pow(sum_s / kSets, 2));
  EXPECT_NEAR(se_g / spread_g, 1.0, 0.15) << se_g << " vs " << spread_g;
  EXPECT_NEAR(se_s / spread_s, 1.0, 0.15) << se_s << " vs " << spread_s;
}

TEST(MfrFit, AChangeWithinItsStandardErrorIsRefused) {
  // The same noisy data, fitted from present coefficients a tenth of a standard error from the
  // least-squares values, and from three standard errors away: the first change is refused, the
  // second made.
  const auto rows = generated(120.0, 0.05);
  const MfrFit reference = fit_mfr_coefficients(FeederModel(ScrewGeometry{}, kPowderA, kShipped), rows);
  ASSERT_TRUE(reference.phi_gap.fitted() && reference.phi_screw_eta.fitted());
  auto from = [&](double standard_errors) {
    MfrCoefficients present = reference.coefficients;
    present.phi_gap += standard_errors * reference.phi_gap.std_error;
    present.phi_screw_eta -= standard_errors * reference.phi_screw_eta.std_error;
    return std::pair{present, fit_mfr_coefficients(FeederModel(ScrewGeometry{}, kPowderA, present), rows)};
  };
  const auto [near_present, near] = from(0.1);
  EXPECT_EQ(near.phi_gap.verdict, CoefficientVerdict::kUncertain);
  EXPECT_EQ(near.phi_screw_eta.verdict, CoefficientVerdict::kUncertain);
  EXPECT_EQ(near.coefficients.phi_gap, near_present.phi_gap);
  EXPECT_EQ(near.coefficients.phi_screw_eta, near_present.phi_screw_eta);
  EXPECT_NEAR(near.phi_gap.proposed, reference.coefficients.phi_gap, 1e-3 * reference.phi_gap.std_error);
  EXPECT_NE(describe(near.phi_gap, 3).find("changes it by less than its standard error"), std::string::npos)
      << describe(near.phi_gap, 3);

  const auto [far_present, far] = from(3.0);
  ASSERT_TRUE(far.phi_gap.fitted());
  ASSERT_TRUE(far.phi_screw_eta.fitted());
  EXPECT_NEAR(far.coefficients.phi_gap, reference.coefficients.phi_gap, 1e-3 * reference.phi_gap.std_error);
  EXPECT_EQ(far.phi_gap.present, far_present.phi_gap);
  EXPECT_NE(describe(far.phi_gap, 3).find(" +- "), std::string::npos) << describe(far.phi_gap, 3);
}

}  // namespace
}  // namespace afsd::feeder
