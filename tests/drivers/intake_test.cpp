// The TPDO intake of a CiA 402 drive on a bus that may carry junk (drivers/ds402/cia402_drive.cpp,
// drivers/asda_a2/asda_a2.cpp): each rule with a sample that only it stops.
#include <gtest/gtest.h>

#include <chrono>

#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/ds402/cia402.hpp"

namespace afsd::asda_a2 {
namespace {

using std::chrono::milliseconds;
constexpr std::uint16_t kOperationEnabled = 0x0237;  // remote, operation enabled, voltage, quick stop off
constexpr std::uint16_t kFault = 0x0208;

// Output rpm = units / 10 (0.1 rpm units, gear 1); torque % = units / 10.
Profile limited() {
  Profile p;
  p.plausibility.speed_max_output_rpm = 300.0;
  p.plausibility.acceleration_max_output_rpm_s = 1000.0;  // 10 rpm per 10 ms sample
  p.plausibility.torque_max_percent = 350.0;
  p.plausibility.torque_slew_max_percent_s = 20000.0;  // 200 % per 10 ms sample
  p.plausibility.sample_period_s = 0.010;
  return p;
}

class Intake : public ::testing::Test {
 protected:
  // TPDO1: statusword, velocity (0.1 rpm); TPDO2: torque (0.1 %), error code, mode display.
  // Each helper's frame arrives `after` the previous call (one sample period unless told).
  void tpdo1(std::uint16_t statusword, double rpm, std::uint8_t len = 6, milliseconds after = milliseconds(10)) {
    can::Frame f;
    f.id = 0x181;
    f.len = len;
    const auto v = static_cast<std::uint32_t>(static_cast<std::int32_t>(rpm * 10.0));
    f.data = {static_cast<std::uint8_t>(statusword),
              static_cast<std::uint8_t>(statusword >> 8),
              static_cast<std::uint8_t>(v),
              static_cast<std::uint8_t>(v >> 8),
              static_cast<std::uint8_t>(v >> 16),
              static_cast<std::uint8_t>(v >> 24),
              0,
              0};
    now_ += after;
    drive_.on_tpdo(1, f, now_);
  }
  void tpdo2(double torque_percent, std::uint16_t error_code = 0, milliseconds after = milliseconds(10)) {
    can::Frame f;
    f.id = 0x281;
    f.len = 5;
    const auto t = static_cast<std::uint16_t>(static_cast<std::int16_t>(torque_percent * 10.0));
    f.data = {static_cast<std::uint8_t>(t),
              static_cast<std::uint8_t>(t >> 8),
              static_cast<std::uint8_t>(error_code),
              static_cast<std::uint8_t>(error_code >> 8),
              3,
              0,
              0,
              0};
    now_ += after;
    drive_.on_tpdo(2, f, now_);
  }
  // The master sends a SYNC `after` the previous call.
  void sync(milliseconds after) {
    now_ += after;
    drive_.on_sync(now_);
  }
  void running_at(double rpm) {
    for (int i = 0; i < 3; ++i) tpdo1(kOperationEnabled, rpm);
    ASSERT_EQ(drive_.state(), ds402::State::kOperationEnabled);
    ASSERT_DOUBLE_EQ(drive_.actual_output_rpm(), rpm);
  }

  AsdaA2Drive drive_{1, limited()};
  canopen::TimePoint now_{std::chrono::seconds(100)};
};

TEST_F(Intake, APdoOfAnotherLengthIsCountedAndNotDecoded) {
  running_at(50.0);
  const auto updates = drive_.feedback().updates;
  tpdo1(kOperationEnabled, 60.0, 7);  // longer
  tpdo1(kFault, 60.0, 5);             // shorter
  EXPECT_EQ(drive_.intake().length_errors, 2u);
  EXPECT_EQ(drive_.feedback().updates, updates);
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 50.0);
  EXPECT_EQ(drive_.state(), ds402::State::kOperationEnabled);
}

TEST_F(Intake, ASpeedBeyondTheLimitIsHeldAtTheLastGoodSample) {
  running_at(50.0);
  tpdo1(kOperationEnabled, 400.0);
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 50.0);
  EXPECT_EQ(drive_.intake().implausible, 1u);
  EXPECT_EQ(drive_.intake().implausible_in_a_row, 1u);
  tpdo1(kOperationEnabled, -12000.0);
  EXPECT_EQ(drive_.intake().implausible_in_a_row, 2u);
  tpdo1(kOperationEnabled, 51.0);  // good again
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 51.0);
  EXPECT_EQ(drive_.intake().implausible, 2u);
  EXPECT_EQ(drive_.intake().implausible_in_a_row, 0u);
}

TEST_F(Intake, ASpeedRisingFasterThanTheDriveCanIsHeldButAStallIsTaken) {
  running_at(50.0);
  tpdo1(kOperationEnabled, 70.0);  // +20 rpm in 10 ms: 2000 rpm/s
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 50.0);
  EXPECT_EQ(drive_.intake().implausible, 1u);
  tpdo1(kOperationEnabled, -45.0);  // a reversal through zero in one sample
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 50.0);
  tpdo1(kOperationEnabled, 59.0);  // 9 rpm over the 30 ms since the last good sample: plausible
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 59.0);
  tpdo1(kOperationEnabled, 0.0);  // a jam stalls the screw at once
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 0.0);
  EXPECT_EQ(drive_.intake().implausible, 2u);
}

TEST_F(Intake, TorqueBeyondTheLimitOrSteeperThanTheSlewIsHeld) {
  running_at(50.0);
  tpdo2(20.0);
  tpdo2(300.0);  // +280 % in 10 ms, steeper than 200 % per sample
  EXPECT_DOUBLE_EQ(drive_.actual_torque_percent(), 20.0);
  tpdo2(3000.0);  // beyond 350 %, however long since the last good sample
  EXPECT_DOUBLE_EQ(drive_.actual_torque_percent(), 20.0);
  EXPECT_EQ(drive_.intake().implausible, 2u);
  tpdo2(300.0);  // +280 % over the 30 ms since the last good sample: plausible
  EXPECT_DOUBLE_EQ(drive_.actual_torque_percent(), 300.0);
}

// The loop stalls for five periods after a SYNC: the drive's answer to it arrives late, and its
// answer to the next SYNC, one period after that, carries five periods of change. Judged over the
// SYNCs the samples answer (50 ms apart) it is plausible; over their arrivals (10 ms) it was not.
// The torque of the same SYNC is judged against its own TPDO's last sample, not the speed's TPDO
// taken a moment before.
TEST_F(Intake, ASampleAfterAStallIsJudgedOverTheSyncsItAnswers) {
  running_at(50.0);
  sync(milliseconds(5));
  tpdo1(kOperationEnabled, 50.0, 6, milliseconds(5));
  tpdo2(20.0, 0, milliseconds(0));
  sync(milliseconds(5));                                // answered at once ...
  tpdo1(kOperationEnabled, 50.0, 6, milliseconds(50));  // ... but read 50 ms later: the loop stalled
  tpdo2(20.0, 0, milliseconds(0));
  sync(milliseconds(0));                                // the loop's next cycle
  tpdo1(kOperationEnabled, 90.0, 6, milliseconds(10));  // +40 rpm: 800 rpm/s over the 50 ms between the SYNCs
  tpdo2(320.0, 0, milliseconds(0));                     // +300 %: 6000 %/s over the same 50 ms
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 90.0);
  EXPECT_DOUBLE_EQ(drive_.actual_torque_percent(), 320.0);
  EXPECT_EQ(drive_.intake().implausible, 0u);
  sync(milliseconds(0));
  tpdo1(kOperationEnabled, 120.0, 6, milliseconds(10));  // +30 rpm in one period: still caught
  EXPECT_DOUBLE_EQ(drive_.actual_output_rpm(), 90.0);
  EXPECT_EQ(drive_.intake().implausible, 1u);
}

TEST_F(Intake, AStateChangeIsTakenOnlyWhenTheNextSampleAgrees) {
  running_at(50.0);
  tpdo1(kFault, 50.0);  // one corrupted statusword
  EXPECT_EQ(drive_.state(), ds402::State::kOperationEnabled);
  tpdo1(kOperationEnabled, 50.0);
  EXPECT_EQ(drive_.state(), ds402::State::kOperationEnabled);
  EXPECT_EQ(drive_.intake().implausible, 1u);  // the change did not persist
  tpdo1(kFault, 50.0);                         // a real fault persists
  tpdo1(kFault, 50.0);
  EXPECT_EQ(drive_.state(), ds402::State::kFault);
  EXPECT_EQ(drive_.intake().implausible, 1u);
}

TEST_F(Intake, AStatuswordOfNoStateIsImplausible) {
  running_at(50.0);
  tpdo1(0x0004, 50.0);  // switched on without ready to switch on: no CiA 402 state
  tpdo1(0x0004, 50.0);
  EXPECT_EQ(drive_.state(), ds402::State::kOperationEnabled);
  EXPECT_EQ(drive_.intake().implausible, 2u);
}

TEST_F(Intake, AnErrorCodeChangeIsTakenOnlyWhenTheNextSampleAgrees) {
  running_at(50.0);
  tpdo2(20.0);
  tpdo2(20.0, kOverloadCode);  // one corrupted 0x603F: no overload alarm
  tpdo2(20.0);
  EXPECT_EQ(drive_.alarm(), nullptr);
  EXPECT_EQ(drive_.intake().implausible, 1u);
  tpdo2(20.0, kOverloadCode);
  tpdo2(20.0, kOverloadCode);
  ASSERT_NE(drive_.alarm(), nullptr);
  EXPECT_STREQ(drive_.alarm()->id, "AL006");
}

// A fault changes the state (TPDO1) and 0x603F (TPDO2) together, and the state moves on (fault
// reaction active, then fault) while 0x603F waits for its second sample: each is confirmed by
// its own TPDO.
TEST_F(Intake, StateAndErrorCodeAreConfirmedEachByItsOwnTpdo) {
  running_at(50.0);
  tpdo2(20.0);
  constexpr std::uint16_t kFaultReactionActive = 0x020F;
  tpdo1(kFaultReactionActive, 40.0);
  tpdo2(20.0, 0x8611);
  tpdo1(kFaultReactionActive, 20.0);
  EXPECT_EQ(drive_.state(), ds402::State::kFaultReactionActive);
  tpdo2(20.0, 0x8611);
  tpdo1(kFault, 0.0);
  ASSERT_NE(drive_.alarm(), nullptr);
  EXPECT_STREQ(drive_.alarm()->id, "AL009");
  tpdo1(kFault, 0.0);
  EXPECT_EQ(drive_.state(), ds402::State::kFault);
  EXPECT_EQ(drive_.intake().implausible, 0u);
}

// A fault at low speed: the drive stops within one period, so fault reaction active is in one
// sample only and the next says fault. That is a real sequence, not a change taken back: no junk,
// and the fault is taken once confirmed.
TEST_F(Intake, AStateThatLastsLessThanOnePeriodIsNoJunk) {
  running_at(5.0);
  constexpr std::uint16_t kFaultReactionActive = 0x020F;
  tpdo1(kFaultReactionActive, 0.0);
  tpdo1(kFault, 0.0);
  EXPECT_EQ(drive_.state(), ds402::State::kOperationEnabled);
  tpdo1(kFault, 0.0);
  EXPECT_EQ(drive_.state(), ds402::State::kFault);
  EXPECT_EQ(drive_.intake().implausible, 0u);
}

// A drive that stopped by itself reports why in its first samples after the boot, and the master's
// enable may clear it in the next period: that first sample is taken as it comes.
TEST_F(Intake, TheFirstSampleOfEachTpdoAfterABootIsTakenAsItComes) {
  running_at(50.0);
  tpdo2(20.0);
  drive_.restart_intake();
  constexpr std::uint16_t kSwitchOnDisabled = 0x0240;
  tpdo1(kSwitchOnDisabled, 0.0);
  tpdo2(0.0, 0x8130);
  EXPECT_EQ(drive_.state(), ds402::State::kSwitchOnDisabled);
  ASSERT_NE(drive_.alarm(), nullptr);
  EXPECT_STREQ(drive_.alarm()->id, "AL180");
  tpdo2(0.0, 0);  // from the second sample on, a change waits for confirmation again
  EXPECT_EQ(drive_.feedback().error_code, 0x8130);
  EXPECT_EQ(drive_.intake().implausible, 0u);
}

}  // namespace
}  // namespace afsd::asda_a2
