// Jam detection (level, slope, alarm), the clearing manoeuvre and the lock-out after too many tries.
#include <gtest/gtest.h>

#include "daemon/control/jam_supervisor.hpp"

namespace afsd::control {
namespace {

constexpr double kDt = 0.002;

JamParameters parameters() {
  JamParameters c;
  c.torque_limit_percent = 80.0;
  c.torque_hold_ms = 100.0;
  c.torque_slope_percent_s = 800.0;
  c.slope_window_ms = 50.0;
  c.reverse_rpm = 30.0;
  c.reverse_angle_deg = 180.0;
  c.forward_rpm = 30.0;
  c.forward_angle_deg = 180.0;
  c.resume_factor = 0.7;
  c.max_tries = 2;
  return c;
}

JamInputs feeding(double torque_percent, double omega_rpm = 60.0) {
  JamInputs in;
  in.screw_torque_percent = torque_percent;
  in.screw_omega_rpm = omega_rpm;
  in.omega_cmd_rpm = omega_rpm;
  in.feeding = true;
  return in;
}

TEST(JamSupervisor, NormalTorqueIsNoJam) {
  JamSupervisor jam(parameters());
  for (int i = 0; i < 5000; ++i) EXPECT_EQ(jam.update(feeding(40.0), kDt).phase, JamPhase::kMonitoring);
}

TEST(JamSupervisor, LevelAboveLimitForHoldTime) {
  JamSupervisor jam(parameters());
  int cycles = 0;
  JamOutputs out;
  do {
    out = jam.update(feeding(85.0), kDt);
    ++cycles;
  } while (out.event == JamEvent::kNone && cycles < 1000);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_EQ(cycles, 50);  // 100 ms at 2 ms
  EXPECT_STREQ(out.cause, "torque above limit");
  EXPECT_TRUE(out.screw_owned);
  EXPECT_EQ(out.screw_omega_rpm, 0.0);
}

TEST(JamSupervisor, ShortSpikeBelowHoldTimeIsNoJam) {
  JamSupervisor jam(parameters());
  for (int i = 0; i < 20; ++i) EXPECT_EQ(jam.update(feeding(85.0), kDt).event, JamEvent::kNone);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(jam.update(feeding(40.0), kDt).event, JamEvent::kNone);
}

// A rise faster than the slope limit that goes on for the hold time is a jam, caught by the slope
// before the level (above the limit for the same hold time) would be.
TEST(JamSupervisor, FastRiseThatGoesOnIsAJamBeforeTheLevel) {
  JamSupervisor jam(parameters());
  for (int i = 0; i < 100; ++i) jam.update(feeding(30.0), kDt);
  JamOutputs out;
  double torque = 30.0;
  int cycles = 0;
  do {
    torque += 2000.0 * kDt;  // 2000 %/s
    out = jam.update(feeding(torque), kDt);
    ++cycles;
  } while (out.event == JamEvent::kNone && cycles < 200);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_STREQ(out.cause, "torque rising too fast");
  // Rising fast from 20 ms on (slope window filled past 800 %/s, torque above half the limit),
  // so the slope's hold ends at about 120 ms; the level's, above 80 % from 25 ms, would at 125 ms.
  EXPECT_LE(cycles * kDt, 0.125);
}

// One fast step that then stays (below the level) is no jam: the slope holds for less than the
// hold time before the step leaves the slope window.
TEST(JamSupervisor, OneFastStepIsNoJam) {
  JamSupervisor jam(parameters());
  for (int i = 0; i < 100; ++i) jam.update(feeding(30.0), kDt);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(jam.update(feeding(75.0), kDt).event, JamEvent::kNone) << i;
}

TEST(JamSupervisor, OverloadAlarmIsAJam) {
  JamSupervisor jam(parameters());
  JamInputs in = feeding(40.0);
  in.overload_alarm = true;
  const JamOutputs out = jam.update(in, kDt);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_STREQ(out.cause, "drive overload alarm");
}

// Drives the manoeuvre with a screw that follows the command exactly; returns the final outputs.
JamOutputs run_clearing(JamSupervisor& jam, bool faulted_first, int* reverse_cycles) {
  JamOutputs out = jam.update(
      [] {
        JamInputs in = feeding(40.0);
        in.overload_alarm = true;
        return in;
      }(),
      kDt);
  double omega = 60.0;
  bool faulted = faulted_first;
  *reverse_cycles = 0;
  for (int i = 0; i < 10000 && out.event != JamEvent::kCleared; ++i) {
    JamInputs in;
    in.screw_omega_rpm = omega;
    in.drive_faulted = faulted;
    in.overload_alarm = faulted;  // the overload the jam tripped, named in 0x603F until the reset
    in.feeding = true;
    out = jam.update(in, kDt);
    if (out.request_fault_reset) faulted = false;
    if (out.screw_owned) omega = out.screw_omega_rpm;
    if (out.phase == JamPhase::kReversing) ++*reverse_cycles;
  }
  return out;
}

TEST(JamSupervisor, ClearingStopsResetsReversesForwardsAndResumesLower) {
  JamSupervisor jam(parameters());
  int reverse_cycles = 0;
  const JamOutputs out = run_clearing(jam, true, &reverse_cycles);
  EXPECT_EQ(out.event, JamEvent::kCleared);
  EXPECT_EQ(out.phase, JamPhase::kMonitoring);
  EXPECT_FALSE(out.screw_owned);
  EXPECT_NEAR(out.omega_cap_rpm, 0.7 * 60.0, 1e-9);
  // 180 deg at 30 rpm = 1 s = 500 cycles (+1 for the first cycle at the previous speed).
  EXPECT_NEAR(reverse_cycles, 500, 2);
}

// Torque at standstill (a screw held in packed powder, a screw the operator stopped) is no jam: only
// a screw asked to turn jams. bench/soak.sh found one declared at 0 rpm, which then capped the
// resumed feeding at 0.7 x 0 rpm.
TEST(JamSupervisor, TorqueAboveTheLimitWhileNotFeedingIsNoJam) {
  JamSupervisor jam(parameters());
  JamInputs held = feeding(300.0, 0.0);
  held.feeding = false;
  for (int i = 0; i < 5000; ++i) ASSERT_EQ(jam.update(held, kDt).event, JamEvent::kNone) << "cycle " << i;
  int cycles = 0;
  JamOutputs out;
  do {
    out = jam.update(feeding(300.0), kDt);
    ++cycles;
  } while (out.event == JamEvent::kNone && cycles < 1000);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_EQ(cycles, 50);  // the hold time counts from the first cycle of feeding
}

// An overload alarm at standstill (not feeding), then the manoeuvre with a screw that follows its
// command; returns the outputs of the cycle that cleared it.
JamOutputs clear_an_overload_at_standstill(JamSupervisor& jam) {
  JamInputs overloaded;
  overloaded.overload_alarm = true;
  JamOutputs out = jam.update(overloaded, kDt);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  double omega = 0.0;
  for (int i = 0; i < 10000 && out.event != JamEvent::kCleared; ++i) {
    JamInputs in;
    in.screw_omega_rpm = omega;
    out = jam.update(in, kDt);
    if (out.screw_owned) omega = out.screw_omega_rpm;
  }
  EXPECT_EQ(out.event, JamEvent::kCleared);
  return out;
}

TEST(JamSupervisor, AJamAtStandstillSetsNoSpeedCapOfItsOwn) {
  JamSupervisor first(parameters());
  EXPECT_GT(clear_an_overload_at_standstill(first).omega_cap_rpm, 1e299);  // no cap, not 0 rpm
  // After a jam while feeding at 60 rpm, one at standstill keeps that speed to resume from.
  JamSupervisor after_feeding(parameters());
  int reverse_cycles = 0;
  EXPECT_NEAR(run_clearing(after_feeding, false, &reverse_cycles).omega_cap_rpm, 0.7 * 60.0, 1e-9);
  EXPECT_NEAR(clear_an_overload_at_standstill(after_feeding).omega_cap_rpm, 0.7 * 60.0, 1e-9);
}

TEST(JamSupervisor, TooManyTriesLocksOutUntilTheOperatorClears) {
  JamSupervisor jam(parameters());
  int reverse_cycles = 0;
  EXPECT_EQ(run_clearing(jam, false, &reverse_cycles).event, JamEvent::kCleared);
  EXPECT_EQ(run_clearing(jam, false, &reverse_cycles).event, JamEvent::kCleared);
  JamInputs in = feeding(40.0);
  in.overload_alarm = true;
  const JamOutputs third = jam.update(in, kDt);
  EXPECT_EQ(third.event, JamEvent::kLockedOut);
  EXPECT_TRUE(third.safe_stop);
  for (int i = 0; i < 1000; ++i) EXPECT_TRUE(jam.update(feeding(0.0, 0.0), kDt).safe_stop);
  jam.operator_clear();
  const JamOutputs after = jam.update(feeding(0.0, 0.0), kDt);
  EXPECT_FALSE(after.safe_stop);
  EXPECT_EQ(after.tries, 0);
  EXPECT_GT(after.omega_cap_rpm, 1e100);
}

// 0x603F keeps naming AL006 until the drive's fault is reset: the same overload, still reported
// after the operator's clear-jam, is no new jam, but the drive is reset; the next overload after
// the reset is a jam.
TEST(JamSupervisor, AnOverloadStillReportedAfterClearJamIsNoNewJam) {
  JamSupervisor jam(parameters());
  int reverse_cycles = 0;
  EXPECT_EQ(run_clearing(jam, false, &reverse_cycles).event, JamEvent::kCleared);
  EXPECT_EQ(run_clearing(jam, false, &reverse_cycles).event, JamEvent::kCleared);
  JamInputs overloaded = feeding(0.0, 0.0);
  overloaded.overload_alarm = true;
  overloaded.drive_faulted = true;
  EXPECT_EQ(jam.update(overloaded, kDt).event, JamEvent::kLockedOut);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(jam.update(overloaded, kDt).safe_stop);
  jam.operator_clear();
  for (int i = 0; i < 100; ++i) {
    const JamOutputs out = jam.update(overloaded, kDt);
    ASSERT_EQ(out.event, JamEvent::kNone) << "cycle " << i << ": " << out.cause;
    EXPECT_EQ(out.phase, JamPhase::kMonitoring);
    EXPECT_FALSE(out.safe_stop);
    EXPECT_TRUE(out.request_fault_reset);  // the drive left in Fault is reset
  }
  EXPECT_EQ(jam.update(feeding(40.0), kDt).event, JamEvent::kNone);  // reset: 0x603F clear
  JamInputs again = feeding(40.0);
  again.overload_alarm = true;
  const JamOutputs out = jam.update(again, kDt);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_STREQ(out.cause, "drive overload alarm");
  EXPECT_EQ(out.tries, 1);
}

TEST(JamSupervisor, ScrewThatWillNotTurnBackIsAFurtherTry) {
  JamSupervisor jam(parameters());
  JamInputs in = feeding(40.0);
  in.overload_alarm = true;
  jam.update(in, kDt);
  JamOutputs out;
  JamInputs stuck;  // never moves
  for (int i = 0; i < 5000; ++i) {
    out = jam.update(stuck, kDt);
    if (out.event != JamEvent::kNone) break;
  }
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_STREQ(out.cause, "clearing manoeuvre did not turn the screw");
  EXPECT_EQ(out.tries, 2);
}

// Jammed by torque, then, at `phase`, the drive trips with a fault that is not an overload (AL001
// overcurrent: EMCY 0x2310). Returns the outputs of the cycle that fault was first seen in.
JamOutputs trip_without_overload_at(JamSupervisor& jam, JamPhase phase) {
  JamOutputs out;
  for (int i = 0; i < 1000 && out.event != JamEvent::kDetected; ++i) out = jam.update(feeding(300.0), kDt);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  double omega = 60.0;
  for (int i = 0; i < 10000 && out.phase != phase; ++i) {
    JamInputs in;
    in.screw_omega_rpm = omega;
    out = jam.update(in, kDt);
    if (out.screw_owned) omega = out.screw_omega_rpm;
  }
  EXPECT_EQ(out.phase, phase);
  JamInputs tripped;
  tripped.screw_omega_rpm = omega;
  tripped.drive_faulted = true;
  return jam.update(tripped, kDt);
}

// bench/soak.sh: an overcurrent fault of the screw drive while the jam was being cleared was reset by
// the supervisor, which then went on turning the screw instead of a safe stop. Only the overload is the
// jam's to reset; any other fault locks out (the loop safe-stops on it) and is never reset here.
TEST(JamSupervisor, ADriveFaultOtherThanOverloadWhileClearingLocksOutWithoutAReset) {
  for (const JamPhase phase : {JamPhase::kStopping, JamPhase::kReversing, JamPhase::kForwarding}) {
    SCOPED_TRACE(to_string(phase));
    JamSupervisor jam(parameters());
    const JamOutputs out = trip_without_overload_at(jam, phase);
    EXPECT_EQ(out.event, JamEvent::kLockedOut);
    EXPECT_STREQ(out.cause, "drive fault other than overload while clearing");
    EXPECT_TRUE(out.safe_stop);
    EXPECT_FALSE(out.request_fault_reset);
    EXPECT_FALSE(out.screw_owned);
    JamInputs still_faulted;
    still_faulted.drive_faulted = true;
    for (int i = 0; i < 1000; ++i) {
      const JamOutputs later = jam.update(still_faulted, kDt);
      ASSERT_TRUE(later.safe_stop) << "cycle " << i;
      ASSERT_FALSE(later.request_fault_reset) << "cycle " << i;
    }
  }
}

// The drive's overload again while clearing is the jam again: reset, and a further try.
TEST(JamSupervisor, AnOverloadWhileClearingIsAFurtherTry) {
  JamSupervisor jam(parameters());
  int reverse_cycles = 0;
  run_clearing(jam, false, &reverse_cycles);  // one try behind
  JamOutputs out;
  for (int i = 0; i < 1000 && out.event != JamEvent::kDetected; ++i) out = jam.update(feeding(300.0), kDt);
  for (int i = 0; i < 10000 && out.phase != JamPhase::kReversing; ++i) {
    JamInputs in;
    out = jam.update(in, kDt);
  }
  JamInputs overloaded;
  overloaded.screw_omega_rpm = -30.0;
  overloaded.drive_faulted = true;
  overloaded.overload_alarm = true;
  out = jam.update(overloaded, kDt);
  EXPECT_EQ(out.event, JamEvent::kLockedOut);  // max_tries 2: the third try locks out
  EXPECT_STREQ(out.cause, "drive overload during clearing");
  JamSupervisor fresh(parameters());
  for (int i = 0; i < 1000 && out.event != JamEvent::kDetected; ++i) out = fresh.update(feeding(300.0), kDt);
  for (int i = 0; i < 10000 && out.phase != JamPhase::kReversing; ++i) out = fresh.update(JamInputs{}, kDt);
  out = fresh.update(overloaded, kDt);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_EQ(out.phase, JamPhase::kStopping);
  EXPECT_EQ(out.tries, 2);
  EXPECT_TRUE(fresh.update(overloaded, kDt).request_fault_reset);
}

// A safe stop in the middle of clearing (a lost heartbeat) has not cleared the jam: the supervisor locks
// out, so the enable after the restart cannot resume the manoeuvre; while monitoring it changes nothing.
TEST(JamSupervisor, AnInterruptedClearingLocksOutAndAnInterruptWhileMonitoringChangesNothing) {
  JamSupervisor monitoring(parameters());
  monitoring.update(feeding(40.0), kDt);
  EXPECT_EQ(monitoring.interrupt("test").event, JamEvent::kNone);
  EXPECT_EQ(monitoring.update(feeding(40.0), kDt).phase, JamPhase::kMonitoring);

  JamSupervisor clearing(parameters());
  JamOutputs out;
  for (int i = 0; i < 1000 && out.event != JamEvent::kDetected; ++i) out = clearing.update(feeding(300.0), kDt);
  for (int i = 0; i < 10000 && out.phase != JamPhase::kReversing; ++i) out = clearing.update(JamInputs{}, kDt);
  out = clearing.interrupt("clearing interrupted by a safe stop");
  EXPECT_EQ(out.event, JamEvent::kLockedOut);
  EXPECT_TRUE(out.safe_stop);
  EXPECT_STREQ(out.cause, "clearing interrupted by a safe stop");
  EXPECT_EQ(clearing.interrupt("again").event, JamEvent::kNone);  // locked out already
  EXPECT_TRUE(clearing.update(feeding(0.0, 0.0), kDt).safe_stop);
  clearing.operator_clear();
  EXPECT_FALSE(clearing.update(feeding(0.0, 0.0), kDt).safe_stop);
}

// A supervisor with a clean interval of 1 s that has cleared two jams: max_tries (2) are used, so
// the next jam locks out unless a clean interval came first.
JamSupervisor after_two_clearings() {
  JamParameters c = parameters();
  c.clean_interval_s = 1.0;
  JamSupervisor jam(c);
  int reverse_cycles = 0;
  run_clearing(jam, false, &reverse_cycles);
  run_clearing(jam, false, &reverse_cycles);
  return jam;
}

JamInputs overload_while_feeding() {
  JamInputs in = feeding(40.0);
  in.overload_alarm = true;
  return in;
}

TEST(JamSupervisor, CleanIntervalResetsTheTryCount) {
  JamSupervisor jam = after_two_clearings();
  for (int i = 0; i < 600; ++i) jam.update(feeding(40.0), kDt);  // 1.2 s clean
  EXPECT_EQ(jam.update(overload_while_feeding(), kDt).event, JamEvent::kDetected);
}

// The loop passes each cycle's measured dt (daemon/feeder_loop.cpp), also after the cycle timer
// skipped missed periods: the hold counts time, not cycles. 20 cycles of 2 ms and one late cycle of
// 70 ms are 110 ms above the 100 ms hold, a jam; 99 cycles of 1 ms (99 ms) are not.
TEST(JamSupervisor, ALateCycleCountsTheTimeThatPassedTowardsTheHold) {
  JamSupervisor late(parameters());
  for (int i = 0; i < 20; ++i) EXPECT_EQ(late.update(feeding(85.0), kDt).event, JamEvent::kNone) << i;
  const JamOutputs out = late.update(feeding(85.0), 0.070);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_STREQ(out.cause, "torque above limit");

  JamSupervisor fast(parameters());
  for (int i = 0; i < 99; ++i) EXPECT_EQ(fast.update(feeding(85.0), 0.001).event, JamEvent::kNone) << i;
}

// Two late cycles of 0.6 s each are a clean interval of 1 s: the try count resets, so the next jam is
// cleared again instead of locking out (max_tries 2 were used).
TEST(JamSupervisor, LateCyclesCountTheirTimeTowardsTheCleanInterval) {
  JamSupervisor jam = after_two_clearings();
  jam.update(feeding(40.0), 0.6);
  jam.update(feeding(40.0), 0.6);
  const JamOutputs out = jam.update(overload_while_feeding(), kDt);
  EXPECT_EQ(out.event, JamEvent::kDetected);
  EXPECT_FALSE(out.safe_stop);
  EXPECT_EQ(out.tries, 1);
}

}  // namespace
}  // namespace afsd::control
