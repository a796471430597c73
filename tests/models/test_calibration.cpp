// The calibration the DEM thread and afsd-model share (models/feeder/calibration.hpp) on the issue's
// scenario: the DEM's first point, one point on its gap plateau beyond the model's knee, must leave
// the model as it is and say why.
#include <gtest/gtest.h>

#include <cmath>

#include "models/feeder/calibration.hpp"
#include "tests/support/powders.hpp"

namespace afsd::feeder {
namespace {

const PowderPhysics kPowderA = test::shipped_powder("A").physics;
const MfrCoefficients kShipped = test::shipped_powder("A").mfr;

TEST(Calibration, TheDemsFirstPointChangesNothingAndSaysWhy) {
  // U 10 mm/s, omega 50 rpm, gap 3 mm, 0.971 g/s: above the model's knee (36 rpm) for powder A.
  const FeederModel model(ScrewGeometry{}, kPowderA, kShipped);
  ASSERT_GT(50.0, model.omega_knee_rpm(10.0, 3.0));
  const Calibration c = calibrate(model, {{{10.0, 50.0, 3.0}, 0.971, false}}, {3});
  EXPECT_EQ(c.mfr.coefficients.phi_gap, kShipped.phi_gap);
  EXPECT_EQ(c.mfr.coefficients.phi_screw_eta, kShipped.phi_screw_eta);
  EXPECT_EQ(c.mfr.phi_gap.verdict, CoefficientVerdict::kTooFewPoints);
  EXPECT_EQ(c.mfr.phi_screw_eta.verdict, CoefficientVerdict::kTooFewPoints);
  EXPECT_EQ(c.mfr.phi_gap.branch_points + c.mfr.phi_screw_eta.branch_points, 1u);
  EXPECT_FALSE(c.rf_crit.has_value());
  const std::string report = describe(c);
  EXPECT_NE(report.find("1 point on its branch, 3 needed"), std::string::npos) << report;
  EXPECT_NE(report.find("0 points on its branch, 3 needed"), std::string::npos) << report;
  EXPECT_NE(report.find("RF_crit none (needs jammed and free points: 0 jammed, 1 free)"), std::string::npos) << report;
}

TEST(Calibration, RfCritIsFittedOnlyFromJammedAndFreePoints) {
  const FeederModel model(ScrewGeometry{}, kPowderA, kShipped);
  const std::vector<CalibrationPoint> jammed_only{{{10.0, 120.0, 3.0}, 0.0, true}, {{5.0, 120.0, 3.0}, 0.0, true}};
  const Calibration none = calibrate(model, jammed_only, {3});
  EXPECT_FALSE(none.rf_crit.has_value());
  EXPECT_EQ(describe_rf_crit(none), "none (needs jammed and free points: 2 jammed, 0 free)");

  std::vector<CalibrationPoint> both = jammed_only;
  both.push_back({{20.0, 30.0, 3.0}, 1.84, false});
  const Calibration fitted = calibrate(model, both, {3});
  ASSERT_TRUE(fitted.rf_crit.has_value());
  // Free at RF 1.9 (U 20, 30 rpm), jammed from RF 7.6 (U 10, 120 rpm): the geometric midpoint.
  const double rf_free = model.rf({20.0, 30.0, 3.0}), rf_jammed = model.rf({10.0, 120.0, 3.0});
  EXPECT_NEAR(*fitted.rf_crit, std::sqrt(rf_free * rf_jammed), 1e-9);
  EXPECT_NE(describe_rf_crit(fitted).find("(from 2 jammed and 1 free points)"), std::string::npos)
      << describe_rf_crit(fitted);
}

}  // namespace
}  // namespace afsd::feeder
