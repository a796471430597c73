// The control policy on a plant with acceleration-limited drives: jam limit, clamps with reasons,
// rate limit, start/stop sequencing and U drops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "daemon/control/control_policy.hpp"
#include "tests/support/powders.hpp"

namespace afsd::control {
namespace {

const feeder::FeederModel kModelA = test::shipped_model("A");
constexpr double kGapMm = 3.0;
constexpr double kDt = 0.002;  // 500 Hz

// Velocity loops with acceleration limits, as the drives have.
struct Plant {
  double omega_accel_rpm_s = 300.0;
  double u_accel_mm_s2 = 20.0;
  PlantState state;
  void step(const Setpoint& sp) {
    auto approach = [](double value, double target, double step) {
      return value + std::clamp(target - value, -step, step);
    };
    state.omega_rpm = approach(state.omega_rpm, sp.omega_cmd_rpm, omega_accel_rpm_s * kDt);
    state.u_mm_s = approach(state.u_mm_s, sp.u_cmd_mm_s, u_accel_mm_s2 * kDt);
  }
};

ControlLimits limits() {
  ControlLimits l;
  l.jam_margin_fraction = 0.2;
  l.omega_max_rpm = 120.0;
  l.u_max_mm_s = 30.0;
  l.omega_ramp_rpm_s = 60.0;
  return l;
}

double keep_rf() { return 0.8 * 5.0; }

TEST(ControlPolicy, DisabledCommandsNothing) {
  ControlPolicy policy(limits());
  const Setpoint sp = policy.update(kModelA, kGapMm, {false, false, 80.0, 0.0, 20.0}, {}, {}, kDt);
  EXPECT_EQ(sp.omega_cmd_rpm, 0.0);
  EXPECT_EQ(sp.u_cmd_mm_s, 0.0);
  EXPECT_EQ(sp.clamp_reason, ClampReason::kDisabled);
}

TEST(ControlPolicy, StartRampsUBeforeOmegaAndKeepsRfInside) {
  ControlPolicy policy(limits());
  Plant plant;
  const OperatorRequest request{true, false, 100.0, 0.0, 20.0};
  bool saw_sequencing = false;
  for (int i = 0; i < 5000; ++i) {
    const Setpoint sp = policy.update(kModelA, kGapMm, request, plant.state, {}, kDt);
    saw_sequencing |= sp.clamp_reason == ClampReason::kSequencing;
    ASSERT_LE(sp.omega_cmd_rpm, 0.8 * kModelA.omega_jam_rpm(plant.state.u_mm_s, kGapMm) + 1e-9) << i;
    plant.step(sp);
    ASSERT_LE(kModelA.rf({plant.state.u_mm_s, plant.state.omega_rpm, kGapMm}), keep_rf() + 1e-9) << i;
  }
  EXPECT_TRUE(saw_sequencing);
  EXPECT_NEAR(plant.state.u_mm_s, 20.0, 1e-9);
  EXPECT_NEAR(plant.state.omega_rpm, 100.0, 1e-6);  // 0.8 * omega_jam(20) = 126.7 > 100 asked
}

TEST(ControlPolicy, AskedBeyondTheBoundaryIsClampedWithTheReason) {
  ControlLimits l = limits();
  l.omega_max_rpm = 500.0;
  ControlPolicy policy(l);
  Plant plant;
  plant.state = {10.0, 0.0};
  Setpoint sp;
  for (int i = 0; i < 5000; ++i) {
    sp = policy.update(kModelA, kGapMm, {true, false, 200.0, 0.0, 10.0}, plant.state, {}, kDt);
    plant.step(sp);
  }
  EXPECT_EQ(sp.clamp_reason, ClampReason::kJamMargin);
  EXPECT_NEAR(sp.omega_cmd_rpm, 0.8 * kModelA.omega_jam_rpm(10.0, kGapMm), 1e-9);
  EXPECT_DOUBLE_EQ(sp.omega_asked_rpm, 200.0);
}

TEST(ControlPolicy, MaxSpeedClamp) {
  ControlPolicy policy(limits());
  Plant plant;
  plant.state = {30.0, 0.0};
  Setpoint sp;
  for (int i = 0; i < 5000; ++i) {
    sp = policy.update(kModelA, kGapMm, {true, false, 150.0, 0.0, 30.0}, plant.state, {}, kDt);
    plant.step(sp);
  }
  EXPECT_EQ(sp.clamp_reason, ClampReason::kMaxSpeed);
  EXPECT_DOUBLE_EQ(sp.omega_cmd_rpm, 120.0);
}

TEST(ControlPolicy, IncreasesAreRateLimitedDecreasesAreNot) {
  ControlPolicy policy(limits());
  const PlantState plant{20.0, 0.0};
  const Setpoint first = policy.update(kModelA, kGapMm, {true, false, 100.0, 0.0, 20.0}, plant, {}, kDt);
  EXPECT_EQ(first.clamp_reason, ClampReason::kRateLimit);
  EXPECT_NEAR(first.omega_cmd_rpm, 60.0 * kDt, 1e-12);
  for (int i = 0; i < 2000; ++i) policy.update(kModelA, kGapMm, {true, false, 100.0, 0.0, 20.0}, plant, {}, kDt);
  EXPECT_NEAR(policy.last_omega_cmd_rpm(), 100.0, 1e-9);
  const Setpoint down = policy.update(kModelA, kGapMm, {true, false, 10.0, 0.0, 20.0}, plant, {}, kDt);
  EXPECT_DOUBLE_EQ(down.omega_cmd_rpm, 10.0);
  EXPECT_EQ(down.clamp_reason, ClampReason::kNone);
}

// Issue 4: U drops from 20 to 5 mm/s while omega is asked at 100 rpm: omega follows down in the same
// cycle and RF stays below (1 - margin) RF_crit throughout.
TEST(ControlPolicy, OperatorUDropPullsOmegaDownInTheSameCycle) {
  ControlPolicy policy(limits());
  Plant plant;
  OperatorRequest request{true, false, 100.0, 0.0, 20.0};
  for (int i = 0; i < 5000; ++i) plant.step(policy.update(kModelA, kGapMm, request, plant.state, {}, kDt));
  ASSERT_NEAR(plant.state.omega_rpm, 100.0, 1e-6);
  request.u_mm_s = 5.0;
  const Setpoint drop = policy.update(kModelA, kGapMm, request, plant.state, {}, kDt);
  EXPECT_NEAR(drop.omega_cmd_rpm, 0.8 * kModelA.omega_jam_rpm(5.0, kGapMm), 1e-9);
  EXPECT_EQ(drop.clamp_reason, ClampReason::kJamMargin);
  EXPECT_GT(drop.u_cmd_mm_s, 5.0);  // traverse held while the screw slows
  plant.step(drop);
  for (int i = 0; i < 5000; ++i) {
    const Setpoint sp = policy.update(kModelA, kGapMm, request, plant.state, {}, kDt);
    plant.step(sp);
    ASSERT_LE(kModelA.rf({plant.state.u_mm_s, plant.state.omega_rpm, kGapMm}), keep_rf() + 1e-9) << i;
  }
  EXPECT_NEAR(plant.state.u_mm_s, 5.0, 1e-9);
}

TEST(ControlPolicy, MeasuredUDropPullsOmegaDownInTheSameCycle) {
  ControlPolicy policy(limits());
  Plant plant;
  const OperatorRequest request{true, false, 100.0, 0.0, 20.0};
  for (int i = 0; i < 5000; ++i) plant.step(policy.update(kModelA, kGapMm, request, plant.state, {}, kDt));
  plant.state.u_mm_s = 5.0;  // the traverse is slowed from outside
  const Setpoint sp = policy.update(kModelA, kGapMm, request, plant.state, {}, kDt);
  EXPECT_NEAR(sp.omega_cmd_rpm, 0.8 * kModelA.omega_jam_rpm(5.0, kGapMm), 1e-9);
}

TEST(ControlPolicy, StopBringsOmegaDownBeforeU) {
  ControlPolicy policy(limits());
  Plant plant;
  OperatorRequest request{true, false, 100.0, 0.0, 20.0};
  for (int i = 0; i < 5000; ++i) plant.step(policy.update(kModelA, kGapMm, request, plant.state, {}, kDt));
  request.enabled = false;
  int screw_stopped_at = -1;
  int traverse_stopped_at = -1;
  for (int i = 0; i < 5000; ++i) {
    const Setpoint sp = policy.update(kModelA, kGapMm, request, plant.state, {}, kDt);
    EXPECT_EQ(sp.omega_cmd_rpm, 0.0);
    plant.step(sp);
    if (screw_stopped_at < 0 && plant.state.omega_rpm == 0.0) screw_stopped_at = i;
    if (traverse_stopped_at < 0 && plant.state.u_mm_s == 0.0) traverse_stopped_at = i;
    // The traverse slows only as fast as the screw does: RF never crosses the margin.
    ASSERT_LE(kModelA.rf({plant.state.u_mm_s, plant.state.omega_rpm, kGapMm}), keep_rf() + 1e-9) << i;
  }
  ASSERT_GE(screw_stopped_at, 0);
  EXPECT_LT(screw_stopped_at, traverse_stopped_at);
  EXPECT_EQ(plant.state.omega_rpm, 0.0);
  EXPECT_EQ(plant.state.u_mm_s, 0.0);
}

TEST(ControlPolicy, SafeStopIsScrewFirstWithFaultReason) {
  ControlPolicy policy(limits());
  Plant plant;
  const OperatorRequest request{true, false, 100.0, 0.0, 20.0};
  for (int i = 0; i < 5000; ++i) plant.step(policy.update(kModelA, kGapMm, request, plant.state, {}, kDt));
  Override fault;
  fault.safe_stop = true;
  const Setpoint sp = policy.update(kModelA, kGapMm, request, plant.state, fault, kDt);
  EXPECT_EQ(sp.omega_cmd_rpm, 0.0);
  EXPECT_EQ(sp.clamp_reason, ClampReason::kFault);
  EXPECT_GT(sp.u_cmd_mm_s, 15.0);  // traverse keeps moving while the screw stops
  for (int i = 0; i < 5000; ++i) plant.step(policy.update(kModelA, kGapMm, request, plant.state, fault, kDt));
  EXPECT_EQ(plant.state.u_mm_s, 0.0);
}

TEST(ControlPolicy, MfrTargetInvertedThroughTheModel) {
  ControlPolicy policy(limits());
  Plant plant;
  plant.state = {20.0, 0.0};
  const OperatorRequest request{true, true, 0.0, 1.6, 20.0};
  Setpoint sp;
  for (int i = 0; i < 5000; ++i) {
    sp = policy.update(kModelA, kGapMm, request, plant.state, {}, kDt);
    plant.step(sp);
  }
  EXPECT_EQ(sp.clamp_reason, ClampReason::kNone);
  EXPECT_NEAR(kModelA.mfr_g_s({20.0, sp.omega_cmd_rpm, kGapMm}), 1.6, 1e-9);
}

TEST(ControlPolicy, UnreachableMfrTargetIsClampedAndSaysSo) {
  ControlPolicy policy(limits());
  const PlantState plant{10.0, 0.0};
  const Setpoint low = policy.update(kModelA, kGapMm, {true, true, 0.0, 0.1, 10.0}, plant, {}, kDt);
  EXPECT_EQ(low.clamp_reason, ClampReason::kUnreachable);
  EXPECT_EQ(low.omega_cmd_rpm, 0.0);
  ControlPolicy policy2(limits());
  Setpoint high;
  for (int i = 0; i < 5000; ++i) high = policy2.update(kModelA, kGapMm, {true, true, 0.0, 50.0, 10.0}, plant, {}, kDt);
  EXPECT_EQ(high.clamp_reason, ClampReason::kUnreachable);
  EXPECT_NEAR(high.omega_cmd_rpm, 0.8 * kModelA.omega_jam_rpm(10.0, kGapMm), 1e-9);
}

TEST(ControlPolicy, JamClearingOwnsTheScrewAndHoldsU) {
  ControlPolicy policy(limits());
  Override clearing;
  clearing.screw_owned = true;
  clearing.screw_omega_rpm = -30.0;
  const PlantState plant{20.0, -30.0};
  for (int i = 0; i < 10; ++i) policy.update(kModelA, kGapMm, {true, false, 100.0, 0.0, 20.0}, plant, {}, kDt);
  const Setpoint sp = policy.update(kModelA, kGapMm, {true, false, 100.0, 0.0, 20.0}, plant, clearing, kDt);
  EXPECT_DOUBLE_EQ(sp.omega_cmd_rpm, -30.0);
  EXPECT_EQ(sp.clamp_reason, ClampReason::kJamClearing);
  EXPECT_DOUBLE_EQ(sp.u_cmd_mm_s, 20.0);
}

TEST(ControlPolicy, ResumeCapAfterAJam) {
  ControlPolicy policy(limits());
  Override resumed;
  resumed.omega_cap_rpm = 50.0;
  const PlantState plant{20.0, 50.0};
  Setpoint sp;
  for (int i = 0; i < 3000; ++i)
    sp = policy.update(kModelA, kGapMm, {true, false, 100.0, 0.0, 20.0}, plant, resumed, kDt);
  EXPECT_DOUBLE_EQ(sp.omega_cmd_rpm, 50.0);
  EXPECT_EQ(sp.clamp_reason, ClampReason::kJamResumeCap);
}

}  // namespace
}  // namespace afsd::control
