// The reduced-order feeder model against hand-computed values (Eqs. 11-14, docs/architecture.md section 5) and
// the paper's statements (sections 3.1.1, 3.1.3, 3.2.1).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "models/feeder/feeder_model.hpp"
#include "tests/support/powders.hpp"

namespace afsd::feeder {
namespace {

const ScrewGeometry kRig{};                                        // D_i 20, D_b 16, D_s 8, p 8, t_s 2 mm
const PowderPhysics kPowderA = test::shipped_powder("A").physics;  // 2700 kg/m^3, D50 0.91 mm, RF_crit 5.0
const PowderPhysics kPowderB = test::shipped_powder("B").physics;  // 950 kg/m^3, D50 1.25 mm, RF_crit 15.1
const MfrCoefficients kMfr{0.55, 0.243, 0.3};

// Hand values for the default rig: annulus pi/4 (400 - 64) = 84 pi mm^2, L_eff = 6 mm.
constexpr double kAnnulusMm2 = 84.0 * kPi;

TEST(FeederEquations, EffectivePitchIsPitchMinusBladeThickness) { EXPECT_DOUBLE_EQ(effective_pitch_mm(kRig), 6.0); }

TEST(FeederEquations, ScrewDeliveryEq11) {
  // 84 pi * 6 * 60/60 * 0.5 = 252 pi mm^3/s at 60 rpm.
  EXPECT_NEAR(q_screw_mm3_s(kRig, 60.0), 252.0 * kPi, 1e-9);
  EXPECT_DOUBLE_EQ(annulus_area_mm2(kRig), kAnnulusMm2);
  EXPECT_DOUBLE_EQ(q_screw_mm3_s(kRig, 0.0), 0.0);
}

TEST(FeederEquations, GapTakeAwayEq12) {
  // 10 mm/s * (3 - 0.91) mm * 20 mm * 0.5 = 209 mm^3/s.
  EXPECT_NEAR(q_gap_mm3_s(kRig, 3.0, 0.91, 10.0), 209.0, 1e-9);
  EXPECT_DOUBLE_EQ(q_gap_mm3_s(kRig, 0.91, 0.91, 10.0), 0.0);  // delta = d_p
  EXPECT_DOUBLE_EQ(q_gap_mm3_s(kRig, 0.5, 0.91, 10.0), 0.0);   // delta < d_p: never negative
  EXPECT_DOUBLE_EQ(q_gap_mm3_s(kRig, 3.0, 0.91, 0.0), 0.0);    // U = 0
}

TEST(FeederEquations, FlowRatioEq13AndPackingFractionCancels) {
  const FeederModel model(kRig, kPowderA, kMfr);
  // RF = 84 pi * 6 * (100/60) / (10 * 2.09 * 20) with phi_th cancelling.
  const double expected = 84.0 * kPi * 6.0 * (100.0 / 60.0) / (10.0 * 2.09 * 20.0);
  EXPECT_NEAR(model.rf({10.0, 100.0, 3.0}), expected, 1e-12);
  EXPECT_NEAR(flow_ratio(q_screw_mm3_s(kRig, 100.0, 0.3), q_gap_mm3_s(kRig, 3.0, 0.91, 10.0, 0.3)), expected, 1e-12);
}

TEST(FeederEquations, FlowRatioEdgeCases) {
  const FeederModel model(kRig, kPowderA, kMfr);
  EXPECT_DOUBLE_EQ(model.rf({10.0, 0.0, 3.0}), 0.0);     // omega = 0 feeds nothing
  EXPECT_TRUE(std::isinf(model.rf({0.0, 50.0, 3.0})));   // U = 0: nothing taken away
  EXPECT_TRUE(std::isinf(model.rf({10.0, 50.0, 0.9})));  // gap below d_p
  EXPECT_DOUBLE_EQ(model.rf({0.0, 0.0, 3.0}), 0.0);
}

TEST(JamBoundary, ClosedFormSpeedSolvesRfEqualsCritical) {
  const FeederModel model(kRig, kPowderA, kMfr);
  for (double u : {1.0, 5.0, 10.0, 20.0}) {
    for (double gap : {1.5, 2.0, 3.0, 3.5}) {
      const double omega_jam = model.omega_jam_rpm(u, gap);
      EXPECT_NEAR(model.rf({u, omega_jam, gap}), 5.0, 1e-9) << "U " << u << " gap " << gap;
    }
  }
  // Hand value: 5 * 60 * 10 * 2.09 * 20 / (84 pi * 6) = 79.1985 rpm.
  EXPECT_NEAR(model.omega_jam_rpm(10.0, 3.0), 5.0 * 60.0 * 10.0 * 2.09 * 20.0 / (kAnnulusMm2 * 6.0), 1e-9);
}

TEST(JamBoundary, NoSafeSpeedWhenGapClosedOrTraverseStopped) {
  const FeederModel model(kRig, kPowderA, kMfr);
  EXPECT_DOUBLE_EQ(model.omega_jam_rpm(10.0, 0.91), 0.0);
  EXPECT_DOUBLE_EQ(model.omega_jam_rpm(10.0, 0.5), 0.0);  // never negative
  EXPECT_DOUBLE_EQ(model.omega_jam_rpm(0.0, 3.0), 0.0);
  const Evaluation e = model.evaluate({10.0, 20.0, 0.5});
  EXPECT_FALSE(e.feedable);
  EXPECT_TRUE(e.jammed);
  EXPECT_DOUBLE_EQ(e.mfr_g_s, 0.0);
}

TEST(JamBoundary, VerdictAndMarginAroundTheBoundary) {
  const FeederModel model(kRig, kPowderA, kMfr);
  const double omega_jam = model.omega_jam_rpm(10.0, 3.0);
  const Evaluation below = model.evaluate({10.0, 0.8 * omega_jam, 3.0});
  EXPECT_FALSE(below.jammed);
  EXPECT_NEAR(below.margin, 0.2, 1e-12);
  const Evaluation above = model.evaluate({10.0, 1.1 * omega_jam, 3.0});
  EXPECT_TRUE(above.jammed);
  EXPECT_NEAR(above.margin, -0.1, 1e-12);
}

// Paper section 3.1.1, powder A: "at the translational speed of 10 mm/s, the particles would be
// jammed at omega = 100 rpm, but they could flow at omega = 30 rpm" (both gaps of Fig. 9a).
TEST(JamBoundary, PaperObservationsPowderA) {
  const FeederModel model(kRig, kPowderA, kMfr);
  for (double gap : {2.0, 3.0}) {
    EXPECT_TRUE(model.evaluate({10.0, 100.0, gap}).jammed) << "gap " << gap;
    EXPECT_FALSE(model.evaluate({10.0, 30.0, gap}).jammed) << "gap " << gap;
  }
}

// Paper section 3.1.1: "a narrower clearance ... is more prone to jamming at the same rotational and
// translational speeds" (21 of 25 conditions jam at 2 mm, 13 of 25 at 3 mm), and jamming is likelier
// when omega is large relative to U.
TEST(JamBoundary, NarrowGapJamsMoreConditions) {
  const FeederModel model(kRig, kPowderA, kMfr);
  int jammed_2mm = 0;
  int jammed_3mm = 0;
  for (double u : {1.0, 3.0, 5.0, 10.0, 20.0}) {
    for (double omega : {10.0, 30.0, 60.0, 100.0, 120.0}) {
      jammed_2mm += model.evaluate({u, omega, 2.0}).jammed;
      jammed_3mm += model.evaluate({u, omega, 3.0}).jammed;
      if (model.evaluate({u, omega, 3.0}).jammed) {
        EXPECT_TRUE(model.evaluate({u, omega, 2.0}).jammed);
      }
    }
  }
  EXPECT_GT(jammed_2mm, jammed_3mm);
  EXPECT_GE(jammed_2mm, 15);
  EXPECT_LE(jammed_3mm, 16);
}

TEST(JamBoundary, CriticalRatiosOfTable4OrderThePowders) {
  // At the same point, powder B (RF_crit 15.1) is free where A (5.0) jams.
  const FeederModel a(kRig, kPowderA, kMfr);
  const FeederModel b(kRig, kPowderB, kMfr);
  EXPECT_TRUE(a.evaluate({10.0, 100.0, 3.0}).jammed);
  EXPECT_FALSE(b.evaluate({10.0, 100.0, 3.0}).jammed);
}

TEST(MassFlow, BranchesByHand) {
  const FeederModel model(kRig, kPowderA, kMfr);
  // gap branch: 2.7e-3 g/mm^3 * 0.55 * 10 * 2.09 * 20 = 0.620730 g/s
  EXPECT_NEAR(model.mfr_gap_g_s(10.0, 3.0), 2.7e-3 * 0.55 * 10.0 * 2.09 * 20.0, 1e-12);
  // screw branch at 60 rpm: 2.7e-3 * 0.243 * 84 pi * 6 * 1 = 1.03885 g/s
  EXPECT_NEAR(model.mfr_screw_g_s(60.0), 2.7e-3 * 0.243 * kAnnulusMm2 * 6.0, 1e-12);
}

TEST(MassFlow, NmfrEq14) {
  const FeederModel model(kRig, kPowderA, kMfr);
  // NMFR = MFR / (pi/4 rho (D_i^2 - D_s^2)); 1 g/s -> 1 / (2.7e-3 * 84 pi) mm/s.
  EXPECT_NEAR(model.nmfr_mm_s(1.0), 1.0 / (2.7e-3 * kAnnulusMm2), 1e-12);
}

TEST(MassFlow, SmoothMaximumByHandAtTheKnee) {
  const FeederModel model(kRig, kPowderA, kMfr);
  const double knee = model.omega_knee_rpm(10.0, 3.0);
  const double a = model.mfr_gap_g_s(10.0, 3.0);
  EXPECT_NEAR(model.mfr_screw_g_s(knee), a, 1e-12);  // the branches meet at the knee
  // smax(a, a) = a + eps/2 with eps = 0.3 a.
  EXPECT_NEAR(model.mfr_g_s({10.0, knee, 3.0}), a * 1.15, 1e-12);
}

// Paper section 3.2.1 for powder B at delta = 3 mm: knee about 30 rpm at U 10 mm/s, 60 rpm at 20.
TEST(MassFlow, KneeMatchesPowderBAndGrowsWithU) {
  const FeederModel model(kRig, kPowderB, kMfr);
  EXPECT_NEAR(model.omega_knee_rpm(10.0, 3.0), 30.0, 1.0);
  EXPECT_NEAR(model.omega_knee_rpm(20.0, 3.0), 60.0, 2.0);
  EXPECT_GT(model.omega_knee_rpm(20.0, 3.0), model.omega_knee_rpm(10.0, 3.0));
}

TEST(MassFlow, FlatBelowKneeThenLinearAbove) {
  const FeederModel model(kRig, kPowderB, kMfr);
  const double knee = model.omega_knee_rpm(20.0, 3.0);
  auto slope = [&](double omega) {
    return (model.mfr_g_s({20.0, omega + 1.0, 3.0}) - model.mfr_g_s({20.0, omega - 1.0, 3.0})) / 2.0;
  };
  const double linear_slope = model.mfr_screw_g_s(1.0);
  EXPECT_LT(slope(0.2 * knee), 0.1 * linear_slope);   // flat: set by U and delta
  EXPECT_GT(slope(3.0 * knee), 0.95 * linear_slope);  // linear in omega
  EXPECT_LT(slope(3.0 * knee), 1.0001 * linear_slope);
  // Monotonic everywhere.
  double previous = 0.0;
  for (double omega = 0.0; omega <= 200.0; omega += 5.0) {
    const double mfr = model.mfr_g_s({20.0, omega, 3.0});
    EXPECT_GE(mfr, previous);
    previous = mfr;
  }
}

TEST(MassFlow, GrowsWithGapAndWithU) {
  const FeederModel model(kRig, kPowderA, kMfr);
  EXPECT_LT(model.mfr_g_s({20.0, 60.0, 2.0}), model.mfr_g_s({20.0, 60.0, 3.0}));
  EXPECT_LT(model.mfr_g_s({10.0, 30.0, 3.0}), model.mfr_g_s({20.0, 30.0, 3.0}));
}

TEST(MassFlow, EdgeCases) {
  const FeederModel model(kRig, kPowderA, kMfr);
  EXPECT_DOUBLE_EQ(model.mfr_g_s({10.0, 50.0, 0.91}), 0.0);                        // gap closed
  EXPECT_NEAR(model.mfr_g_s({0.0, 60.0, 3.0}), model.mfr_screw_g_s(60.0), 1e-12);  // U = 0: screw branch
  EXPECT_DOUBLE_EQ(model.mfr_g_s({0.0, 0.0, 3.0}), 0.0);
}

TEST(Inversion, RoundTripAboveTheFloor) {
  const FeederModel model(kRig, kPowderA, kMfr);
  const double limit = model.omega_jam_rpm(20.0, 3.0);
  for (double omega : {5.0, 20.0, 40.0, 80.0, 120.0}) {
    const double target = model.mfr_g_s({20.0, omega, 3.0});
    const Inversion inv = model.invert(target, 20.0, 3.0, limit);
    ASSERT_EQ(inv.status, InversionStatus::kOk) << omega;
    EXPECT_NEAR(inv.omega_rpm, omega, 1e-9 * std::max(1.0, omega));
  }
}

TEST(Inversion, FloorCeilingAndClosedGap) {
  const FeederModel model(kRig, kPowderA, kMfr);
  const double limit = 0.8 * model.omega_jam_rpm(20.0, 3.0);
  const Inversion floor = model.invert(0.5, 20.0, 3.0, limit);
  EXPECT_EQ(floor.status, InversionStatus::kBelowDragOutFloor);
  EXPECT_NEAR(floor.mfr_min_g_s, model.mfr_g_s({20.0, 0.0, 3.0}), 1e-12);
  const Inversion exact_floor = model.invert(floor.mfr_min_g_s, 20.0, 3.0, limit);
  EXPECT_EQ(exact_floor.status, InversionStatus::kOk);
  EXPECT_NEAR(exact_floor.omega_rpm, 0.0, 1e-9);
  const Inversion ceiling = model.invert(model.mfr_g_s({20.0, 1.01 * limit, 3.0}), 20.0, 3.0, limit);
  EXPECT_EQ(ceiling.status, InversionStatus::kAboveJamLimit);
  EXPECT_NEAR(ceiling.mfr_max_g_s, model.mfr_g_s({20.0, limit, 3.0}), 1e-12);
  EXPECT_EQ(model.invert(1.0, 20.0, 0.8, limit).status, InversionStatus::kNotFeedable);
  EXPECT_EQ(model.invert(1.0, 0.0, 3.0, limit).status, InversionStatus::kNotFeedable);
}

}  // namespace
}  // namespace afsd::feeder
