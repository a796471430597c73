// The loop's time step is measured, not nominal: the loop in-process on a simulated clock (the
// simulated drives on an in-process bus stepped every millisecond, the loop every period), with a
// real Fast DDS bridge for the operator's commands. A cycle that comes three periods after the last
// (the cycle timer skipped two after an overrun) must ramp omega and add deposited mass for three
// periods, not one. And junk on the bus (frames on the drives' COB-IDs that they never sent) changes
// neither the totals nor the commands, is counted, and many implausible samples in a row safe-stop.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "config/feeder_config.hpp"
#include "daemon/dds/dds_bridge.hpp"
#include "daemon/feeder_loop.hpp"
#include "daemon/loop_parameters.hpp"
#include "drivers/can/in_process_bus.hpp"
#include "drivers/from_config.hpp"
#include "drivers/sim/sim_rig.hpp"
#include "idl/commandPubSubTypes.h"
#include "tests/dds/dds_test_support.hpp"

namespace afsd::daemon {
namespace {

namespace fdds = eprosima::fastdds::dds;

canopen::TimePoint at(std::int64_t ns) {
  return canopen::TimePoint(std::chrono::duration_cast<canopen::Clock::duration>(std::chrono::nanoseconds(ns)));
}

class LoopOnASimulatedClock : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = config::load_feeder_config(std::string(AFSD_SOURCE_DIR) + "/config/afsd-feeder.yaml");
    config_.dds.domain_id = 150 + ::getpid() % 50;
    config_.dds.profile_file.clear();
    period_ns_ = static_cast<std::int64_t>(1e9 / config_.control.loop_rate_hz);
    screw_bus_ = bus_.open();
    traverse_bus_ = bus_.open();
    master_bus_ = bus_.open();
    model_ = std::make_unique<feeder::FeederModel>(config_.model());
    rig_ = std::make_unique<sim::SimRig>(*screw_bus_, *traverse_bus_, drivers::rig_config(config_), *model_);
    master_ = std::make_unique<canopen::Master>(*master_bus_, drivers::master_config(config_));
    bridge_ = std::make_unique<dds::DdsBridge>(config_.dds, "afsd-feederd-test");
    LoopOptions options;
    options.loop_rate_hz = config_.control.loop_rate_hz;
    options.simulated_bus = true;
    loop_ = std::make_unique<FeederLoop>(
        *master_, *bridge_, drivers::screw_profile(config_), static_cast<canopen::NodeId>(config_.screw_drive.node_id),
        drivers::traverse_profile(config_), static_cast<canopen::NodeId>(config_.traverse_drive.node_id),
        make_loop_parameters(config_, 1), options);
    operator_ = std::make_unique<dds::Participant>(config_.dds.domain_id, "", "test-operator");
    writer_ = operator_->make_writer<msg::FeederCommandPubSubType>(dds::kCommandTopic, dds::TopicQos::kCommand);
    ASSERT_TRUE(test::writer_matched(writer_));
    master_->boot(at(now_ns_));
  }

  // The plant runs every millisecond; the loop cycles once after `periods` periods. `before_cycle`
  // runs just before the loop's cycle (after the drives' frames of the period are on the bus).
  void cycle_after(int periods, const std::function<void()>& before_cycle = {}) {
    const std::int64_t until = now_ns_ + periods * period_ns_;
    while (now_ns_ < until) {
      now_ns_ += 1'000'000;
      rig_->step(at(now_ns_));
    }
    if (before_cycle) before_cycle();
    loop_->step(now_ns_);
  }
  // Running, enabled, at a steady 30 rpm and 10 mm/s for ten more cycles.
  void running_at_30_rpm_and_10_mm_s() {
    ASSERT_TRUE(cycle_until([](const LoopStatus& s) { return s.lifecycle == Lifecycle::kRunning; }));
    command(msg::COMMAND_ENABLE);
    ASSERT_TRUE(cycle_until([](const LoopStatus& s) { return s.enabled; }));
    command(msg::COMMAND_SET, 30.0, 10.0);
    ASSERT_TRUE(cycle_until(
        [](const LoopStatus& s) { return std::abs(s.omega_rpm - 30.0) < 0.05 && std::abs(s.u_mm_s - 10.0) < 0.01; }));
    for (int i = 0; i < 10; ++i) cycle_after(1);
  }
  // A frame on the bus from an endpoint of the test's own, as a tool on the wrong bus would send it.
  void junk(std::uint32_t id, std::initializer_list<std::uint8_t> data) {
    if (!junk_bus_) junk_bus_ = bus_.open();
    can::Frame f;
    f.id = id;
    f.len = static_cast<std::uint8_t>(data.size());
    std::copy(data.begin(), data.end(), f.data.begin());
    ASSERT_EQ(junk_bus_->send(f), can::SendStatus::kOk);
  }
  // Cycles (one period apart) until `done`; commands arrive over real DDS, so each cycle also lets a
  // little real time pass. The bound only ends a hang.
  bool cycle_until(const std::function<bool(const LoopStatus&)>& done) {
    for (int i = 0; i < 20000; ++i) {
      if (done(loop_->status())) return true;
      cycle_after(1);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return done(loop_->status());
  }
  void command(msg::CommandKind kind, double omega_rpm = 0.0, double u_mm_s = 0.0) {
    msg::FeederCommand c;
    c.command_id(++command_id_);
    c.sender("test-operator");
    c.kind(kind);
    if (kind == msg::COMMAND_SET) {
      c.target_mode(msg::TARGET_OMEGA);
      c.omega_target_rpm(omega_rpm);
      c.u_target_given(true);
      c.u_target_mm_s(u_mm_s);
    }
    ASSERT_TRUE(writer_->write(&c));
  }

  config::FeederConfig config_;
  std::int64_t period_ns_ = 0;
  std::int64_t now_ns_ = 1'000'000'000'000;
  can::InProcessBus bus_;
  std::unique_ptr<can::CanBus> screw_bus_, traverse_bus_, master_bus_, junk_bus_;
  std::unique_ptr<feeder::FeederModel> model_;
  std::unique_ptr<sim::SimRig> rig_;
  std::unique_ptr<canopen::Master> master_;
  std::unique_ptr<dds::DdsBridge> bridge_;
  std::unique_ptr<FeederLoop> loop_;
  std::unique_ptr<dds::Participant> operator_;
  fdds::DataWriter* writer_ = nullptr;
  unsigned long long command_id_ = 0;
};

TEST_F(LoopOnASimulatedClock, ACycleAfterSkippedPeriodsRampsAndDepositsForTheTimeThatPassed) {
  running_at_30_rpm_and_10_mm_s();

  // Deposited mass at a steady operating point: three periods' worth in the late cycle.
  double before = loop_->status().deposited_g;
  cycle_after(1);
  const double one_period_g = loop_->status().deposited_g - before;
  before = loop_->status().deposited_g;
  cycle_after(3);
  const double late_cycle_g = loop_->status().deposited_g - before;
  ASSERT_GT(one_period_g, 0.0);
  EXPECT_NEAR(late_cycle_g, 3.0 * one_period_g, 1e-3 * one_period_g);

  // The ramp limit (control.omega_ramp_rpm_s) on the way up to 40 rpm: three periods' increase.
  command(msg::COMMAND_SET, 40.0, 10.0);
  ASSERT_TRUE(cycle_until([](const LoopStatus& s) { return s.omega_cmd_rpm > 30.5; }));
  const double ramp_step_rpm = config_.control.omega_ramp_rpm_s * static_cast<double>(period_ns_) / 1e9;
  double cmd_before = loop_->status().omega_cmd_rpm;
  cycle_after(1);
  EXPECT_NEAR(loop_->status().omega_cmd_rpm - cmd_before, ramp_step_rpm, 1e-9);
  cmd_before = loop_->status().omega_cmd_rpm;
  cycle_after(3);
  EXPECT_NEAR(loop_->status().omega_cmd_rpm - cmd_before, 3.0 * ramp_step_rpm, 1e-9);
}

// Each cycle: the traverse's TPDO1 with a speed of 100,000 rpm (kilograms of deposited mass within
// seconds, as issue 14 saw, if taken), the screw's TPDO2 with 3000 % torque, a screw TPDO1 of 3 bytes, and a malformed
// overload EMCY (no generic error bit) from the screw. Fewer in a row than the bus-integrity limit.
TEST_F(LoopOnASimulatedClock, JunkOnTheDrivesCobIdsChangesNeitherTheTotalsNorTheCommandsAndIsCounted) {
  running_at_30_rpm_and_10_mm_s();
  double before = loop_->status().deposited_g;
  cycle_after(1);
  const double one_period_g = loop_->status().deposited_g - before;
  ASSERT_GT(one_period_g, 0.0);
  const BusJunk clean = loop_->status().bus_junk;
  EXPECT_EQ(clean.total(), 0u);

  before = loop_->status().deposited_g;
  constexpr int kCycles = 50;
  for (int i = 0; i < kCycles; ++i) {
    cycle_after(1, [&] {
      junk(0x182, {0x37, 0x02, 0x40, 0x42, 0x0F, 0x00});  // operation enabled, 1,000,000 x 0.1 rpm
      junk(0x281, {0x30, 0x75, 0x00, 0x00, 0x03});        // 30000 x 0.1 %
      junk(0x181, {0x37, 0x02, 0x00});
      junk(0x081, {0x30, 0x32, 0x00, 0, 0, 0, 0, 0});  // 0x3230 with error register 0
    });
    const LoopStatus s = loop_->status();
    ASSERT_EQ(s.lifecycle, Lifecycle::kRunning) << "cycle " << i << ": " << s.failure.data;
    ASSERT_EQ(s.omega_cmd_rpm, 30.0) << "cycle " << i;
    ASSERT_EQ(s.u_cmd_mm_s, 10.0) << "cycle " << i;
    ASSERT_EQ(s.jams, 0u) << "cycle " << i;
    ASSERT_EQ(s.jam_phase, control::JamPhase::kMonitoring) << "cycle " << i;
  }
  EXPECT_NEAR(loop_->status().deposited_g - before, kCycles * one_period_g, 1e-3 * kCycles * one_period_g);
  const BusJunk counted = loop_->status().bus_junk;
  EXPECT_EQ(counted.pdo_length_errors, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(counted.implausible_samples, static_cast<std::uint64_t>(2 * kCycles));
  EXPECT_EQ(counted.emcy_junk, static_cast<std::uint64_t>(kCycles));
}

TEST_F(LoopOnASimulatedClock, AWellFormedEmcyIsReportedButOnlyUpToTheRate) {
  running_at_30_rpm_and_10_mm_s();
  const double limit = config_.plausibility.emcy_max_per_s;
  cycle_after(1, [&] {
    for (int i = 0; i < static_cast<int>(limit) + 3; ++i) junk(0x081, {0x10, 0x23, 0x01, 0, 0, 0, 0, 0});  // AL001
  });
  EXPECT_EQ(loop_->status().bus_junk.emcy_junk, 3u);
  // A second later, a well-formed overload EMCY is taken (reported), but it is one frame: no jam
  // without the drive's 0x603F saying so.
  for (int i = 0; i < 600; ++i) cycle_after(1);
  cycle_after(1, [&] { junk(0x081, {0x30, 0x32, 0x01, 0, 0, 0, 0, 0}); });
  for (int i = 0; i < 10; ++i) cycle_after(1);
  EXPECT_EQ(loop_->status().bus_junk.emcy_junk, 3u);
  EXPECT_EQ(loop_->status().jams, 0u);
  EXPECT_EQ(loop_->status().lifecycle, Lifecycle::kRunning);
}

TEST_F(LoopOnASimulatedClock, ImplausibleSamplesInARowAreABusIntegritySafeStop) {
  running_at_30_rpm_and_10_mm_s();
  const long limit = config_.plausibility.implausible_in_a_row_max;
  // One fewer than the limit after the drive's real sample: held, counted, still running.
  cycle_after(1, [&] {
    for (long i = 0; i + 1 < limit; ++i) junk(0x181, {0x37, 0x02, 0x40, 0x42, 0x0F, 0x00});
  });
  EXPECT_EQ(loop_->status().lifecycle, Lifecycle::kRunning);
  EXPECT_NEAR(loop_->status().omega_rpm, 30.0, 0.05);
  cycle_after(1, [&] {
    for (long i = 0; i < limit; ++i) junk(0x181, {0x37, 0x02, 0x40, 0x42, 0x0F, 0x00});
  });
  const LoopStatus s = loop_->status();
  EXPECT_EQ(s.lifecycle, Lifecycle::kSafeStop);
  EXPECT_NE(std::string(s.failure.data).find("bus integrity"), std::string::npos) << s.failure.data;
  EXPECT_FALSE(s.enabled);
  // The screw stops on its own good samples.
  EXPECT_TRUE(cycle_until([](const LoopStatus& st) { return std::abs(st.omega_rpm) < 0.5; }));
}

}  // namespace
}  // namespace afsd::daemon
