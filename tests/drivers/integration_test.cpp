// The master against two simulated ASD-A2 drives on the in-process bus, in simulated time: each
// cycle is master.poll -> master.sync_and_write -> rig.step, 2 ms apart, so every assertion is about
// protocol behaviour and none about the speed of this machine.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <thread>

#include "drivers/can/in_process_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/sim/sim_rig.hpp"
#include "recording_drive.hpp"

using namespace afsd;
using namespace std::chrono_literals;
using test::RecordingDrive;

namespace {

constexpr auto kCycle = 2ms;

asda_a2::Profile screw_profile() { return {}; }
asda_a2::Profile traverse_profile() {
  asda_a2::Profile p;
  p.lead_mm_per_rev = 5.0;
  return p;
}

feeder::FeederModel powder_a_model() {
  return feeder::FeederModel(feeder::ScrewGeometry{}, feeder::PowderPhysics{2700.0, 0.91, 5.0}, feeder::MfrCoefficients{});
}

canopen::MasterConfig master_config() {
  canopen::MasterConfig c;
  c.sync_period = kCycle;
  return c;
}

struct Bench {
  explicit Bench(canopen::MasterConfig config = master_config(), sim::RigConfig rig_config = {})
      : master_bus(bus.open()),
        screw_bus(bus.open()),
        traverse_bus(bus.open()),
        model(powder_a_model()),
        rig(*screw_bus, *traverse_bus, rig_config, model),
        master(*master_bus, config),
        screw(1, screw_profile()),
        traverse(2, traverse_profile()) {
    master.add_driver(screw);
    master.add_driver(traverse);
  }

  void cycle() {
    master.poll(now);
    master.sync_and_write(now);
    rig.step(now);
    now += kCycle;
  }
  // Runs cycles until `done` holds; false when it did not within `limit` of simulated time.
  bool run_until(const std::function<bool()>& done, std::chrono::milliseconds limit) {
    const auto end = now + limit;
    while (now < end) {
      if (done()) return true;
      cycle();
    }
    return done();
  }
  void run_for(std::chrono::milliseconds d) {
    const auto end = now + d;
    while (now < end) cycle();
  }
  void boot() {
    master.boot(now);
    ASSERT_TRUE(run_until([&] { return screw.boot && traverse.boot; }, 10s));
    ASSERT_TRUE(screw.boot->ok()) << canopen::to_string(screw.boot->status);
    ASSERT_TRUE(traverse.boot->ok()) << canopen::to_string(traverse.boot->status);
  }
  void enable_both() {
    boot();
    screw.enable();
    traverse.enable();
    ASSERT_TRUE(run_until(
        [&] { return screw.state() == ds402::State::kOperationEnabled && traverse.state() == ds402::State::kOperationEnabled; },
        1s));
  }
  const canopen::SdoResult& sdo(std::function<bool()> request, RecordingDrive& d) {
    const std::size_t before = d.sdo_results.size();
    EXPECT_TRUE(request());
    EXPECT_TRUE(run_until([&] { return d.sdo_results.size() > before; }, 5s));
    return d.sdo_results.back();
  }

  can::InProcessBus bus;
  std::unique_ptr<can::CanBus> master_bus, screw_bus, traverse_bus;
  feeder::FeederModel model;
  sim::SimRig rig;
  canopen::Master master;
  RecordingDrive screw, traverse;
  canopen::TimePoint now{std::chrono::seconds(1000)};
};

}  // namespace

TEST(MasterVsSim, BootsAndConfiguresPdosOfTwoNodes) {
  Bench b;
  b.boot();
  EXPECT_TRUE(b.master.all_booted());
  EXPECT_EQ(b.rig.screw().nmt_state(), canopen::NmtState::kOperational);
  EXPECT_EQ(b.rig.traverse().nmt_state(), canopen::NmtState::kOperational);
  // The drive reports what the boot script wrote.
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x1A01, 2, 7); }, b.screw).value, 0x603F0010u);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(2, 0x1600, 0); }, b.traverse).value, 2u);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(2, 0x6060, 0); }, b.traverse).value, 3u);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x1017, 0); }, b.screw).value, 100u);
  EXPECT_EQ(b.screw.sdo_results.front().tag, 7u);
  // Both TPDOs of both drives arrive every SYNC.
  const auto updates = b.screw.feedback().updates;
  b.run_for(100ms);
  EXPECT_EQ(b.screw.feedback().updates - updates, 2u * 50u);
}

TEST(MasterVsSim, SlowDriveBootsWithLongTimeoutButNotWithShortOne) {
  canopen::MasterConfig quick = master_config();
  quick.boot_timeout = 100ms;  // the drive needs 300 ms to boot
  quick.boot_retries = 1;
  Bench b(quick);
  b.master.boot(b.now);
  ASSERT_TRUE(b.run_until([&] { return b.screw.boot && b.traverse.boot; }, 10s));
  EXPECT_EQ(b.screw.boot->status, canopen::BootStatus::kNoBootUp);
  EXPECT_EQ(b.screw.boot->attempts, 2);
  Bench patient;  // 2000 ms default
  patient.boot();
}

TEST(MasterVsSim, ReachesOperationEnabledAndTracksVelocity) {
  Bench b;
  b.enable_both();
  ASSERT_FALSE(b.screw.states.empty());
  EXPECT_EQ(b.screw.states.back().to, ds402::State::kOperationEnabled);
  EXPECT_EQ(b.screw.feedback().mode_display, ds402::kProfileVelocityMode);
  b.traverse.set_target_speed_mm_s(10.0);
  b.run_for(100ms);
  b.screw.set_target_output_rpm(40.0);
  b.run_for(100ms);
  EXPECT_NEAR(b.traverse.actual_speed_mm_s(), 10.0, 0.01);
  EXPECT_NEAR(b.screw.actual_output_rpm(), 40.0, 0.1);
  EXPECT_TRUE(b.screw.feedback().statusword & ds402::statusword::kTargetReached);
  EXPECT_GT(b.screw.actual_torque_percent(), 5.0);  // the feeder model loads the screw
  EXPECT_LT(b.screw.actual_torque_percent(), 100.0);
  // Both targets went out before every SYNC: two RPDOs per SYNC since boot.
  EXPECT_EQ(b.master.statistics().missed_syncs, 0u);
  // Acceleration limit: from 40 to 100 rpm takes 6000 rpm/s -> 10 ms, so after one cycle it is between.
  b.screw.set_target_output_rpm(70.0);
  b.cycle();
  b.cycle();
  b.cycle();
  EXPECT_GT(b.screw.actual_output_rpm(), 40.0);
  EXPECT_LT(b.screw.actual_output_rpm(), 70.0);
}

TEST(MasterVsSim, QuickStopAndDisable) {
  Bench b;
  b.enable_both();
  b.traverse.set_target_speed_mm_s(10.0);
  b.run_for(100ms);
  b.screw.set_target_output_rpm(20.0);
  b.run_for(100ms);
  EXPECT_NEAR(b.screw.actual_output_rpm(), 20.0, 0.1);
  b.screw.quick_stop();
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kQuickStopActive; }, 100ms));
  b.run_for(50ms);
  EXPECT_EQ(b.screw.actual_output_rpm(), 0.0);
  b.screw.disable();
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kSwitchOnDisabled; }, 100ms));
  b.screw.enable();
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kOperationEnabled; }, 100ms));
}

TEST(MasterVsSim, LostHeartbeatDetectedWithinTimeoutPlusOnePeriod) {
  Bench b;
  b.boot();
  b.rig.traverse().set_heartbeat_muted(true);
  ASSERT_TRUE(b.run_until([&] { return b.traverse.lost_at.has_value(); }, 2s));
  const auto latency = *b.traverse.lost_at - *b.traverse.lost_last_seen;
  const auto timeout = b.master.config().heartbeat_consumer_timeout;
  EXPECT_GT(latency, timeout);
  EXPECT_LE(latency, timeout + kCycle);
  EXPECT_TRUE(b.master.heartbeat_lost(2));
  EXPECT_FALSE(b.screw.lost_at.has_value());
  b.rig.traverse().set_heartbeat_muted(false);
  ASSERT_TRUE(b.run_until([&] { return b.traverse.regained_at.has_value(); }, 1s));
  EXPECT_FALSE(b.master.heartbeat_lost(2));
}

TEST(MasterVsSim, EmcyDecodedToDeltaAlarmName) {
  Bench b;
  b.enable_both();
  b.rig.traverse().raise_alarm(0x8611);
  ASSERT_TRUE(b.run_until([&] { return !b.traverse.emcys.empty() && b.traverse.state() == ds402::State::kFault; }, 200ms));
  const auto& e = b.traverse.emcys.back().emcy;
  EXPECT_EQ(e.code, 0x8611);
  EXPECT_EQ(e.error_register, 0x01);
  const asda_a2::Alarm* alarm = asda_a2::find_alarm(e.code);
  ASSERT_NE(alarm, nullptr);
  EXPECT_STREQ(alarm->id, "AL009");
  ASSERT_NE(b.traverse.alarm(), nullptr);  // 0x603F from the TPDO names the same alarm
  EXPECT_STREQ(b.traverse.alarm()->id, "AL009");
  ASSERT_FALSE(b.traverse.error_codes.empty());
  EXPECT_EQ(b.traverse.error_codes.back(), 0x8611);
  EXPECT_TRUE(b.screw.emcys.empty());
}

TEST(MasterVsSim, RecoversAfterFaultReset) {
  Bench b;
  b.enable_both();
  b.rig.screw().raise_alarm(0x2310);  // AL001 overcurrent
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kFault; }, 200ms));
  b.run_for(20ms);
  EXPECT_EQ(b.screw.state(), ds402::State::kFault);  // enable() alone does not leave fault
  b.screw.fault_reset();
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kOperationEnabled; }, 200ms));
  EXPECT_EQ(b.screw.feedback().error_code, 0);
  EXPECT_EQ(b.screw.emcys.back().emcy.code, 0x0000);  // the drive's "error reset" EMCY
  b.traverse.set_target_speed_mm_s(10.0);  // U first: a screw turning over a standing base jams
  b.run_for(100ms);
  b.screw.set_target_output_rpm(10.0);
  b.run_for(100ms);
  EXPECT_NEAR(b.screw.actual_output_rpm(), 10.0, 0.1);
}

TEST(MasterVsSim, SdoTimeoutRetriesThenAbortCodes) {
  Bench b;
  b.boot();
  b.rig.screw().set_sdo_muted(true);
  const auto start = b.now;
  const auto& r = b.sdo([&] { return b.master.sdo_upload(1, 0x6041, 0); }, b.screw);
  EXPECT_EQ(r.abort_code, canopen::sdo_abort::kTimeout);
  EXPECT_EQ(r.attempts, 1 + b.master.config().sdo_retries);
  EXPECT_GE(b.now - start, (1 + b.master.config().sdo_retries) * b.master.config().sdo_timeout);
  EXPECT_STREQ(canopen::sdo_abort_text(r.abort_code), "SDO protocol timed out");
  b.rig.screw().set_sdo_muted(false);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x3000, 0); }, b.screw).abort_code, canopen::sdo_abort::kNoObject);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x1018, 9); }, b.screw).abort_code, canopen::sdo_abort::kNoSubIndex);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_download(1, 0x6041, 0, 1, 2); }, b.screw).abort_code, canopen::sdo_abort::kReadOnly);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_download(1, 0x6060, 0, 3, 4); }, b.screw).abort_code,
            canopen::sdo_abort::kLengthMismatch);
  // Remapping an enabled PDO is refused until it is disabled.
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_download(1, 0x1A00, 0, 0, 1); }, b.screw).abort_code,
            canopen::sdo_abort::kParameterIncompatible);
  const auto& name = b.sdo([&] { return b.master.sdo_upload(1, 0x1008, 0); }, b.screw);
  EXPECT_TRUE(name.ok());
  EXPECT_EQ(b.screw.sdo_data.back(), "ASDA-A2 (simulated)");  // segmented upload, 3 segments
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_download(1, 0x2101, 0, 0x0C, 2); }, b.screw).abort_code, 0u);
}

TEST(MasterVsSim, ScrewJamsPastRfCritAndClearsOnlyByReversing) {
  Bench b;
  b.enable_both();
  const double u_mm_s = 10.0;
  const double omega_jam = b.model.omega_jam_rpm(u_mm_s, 3.0);
  b.traverse.set_target_speed_mm_s(u_mm_s);
  b.run_for(100ms);
  b.screw.set_target_output_rpm(0.9 * omega_jam);
  b.run_for(1000ms);
  EXPECT_FALSE(b.rig.screw_load().jammed());
  const double torque_below = b.screw.actual_torque_percent();
  EXPECT_GT(torque_below, 50.0);  // steep near the boundary
  EXPECT_EQ(b.screw.state(), ds402::State::kOperationEnabled);
  b.screw.set_target_output_rpm(1.1 * omega_jam);
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kFault; }, 2s));
  EXPECT_TRUE(b.rig.screw_load().jammed());
  ASSERT_FALSE(b.screw.emcys.empty());
  EXPECT_EQ(b.screw.emcys.back().emcy.code, asda_a2::kOverloadCode);
  ASSERT_NE(b.screw.alarm(), nullptr);
  EXPECT_TRUE(b.screw.alarm()->jam_signature);
  // A reset and a forward restart trip again: the jam is still there.
  b.screw.fault_reset();
  b.screw.set_target_output_rpm(0.5 * omega_jam);
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kOperationEnabled; }, 200ms));
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kFault; }, 2s));
  // Reverse by more than the clearing angle (180 deg at 30 rpm: 1 s), then forward again runs.
  b.screw.fault_reset();
  b.screw.set_target_output_rpm(-30.0);
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kOperationEnabled; }, 200ms));
  ASSERT_TRUE(b.run_until([&] { return !b.rig.screw_load().jammed(); }, 3s));
  b.screw.set_target_output_rpm(0.5 * omega_jam);
  b.run_for(1500ms);
  EXPECT_EQ(b.screw.state(), ds402::State::kOperationEnabled);
  EXPECT_NEAR(b.screw.actual_output_rpm(), 0.5 * omega_jam, 0.1);
}

TEST(MasterVsSim, TraverseSlowingDownJamsTheScrew) {
  // The screw reads U from the traverse node: the same screw speed jams when U drops.
  Bench b;
  b.enable_both();
  const double omega = 0.8 * b.model.omega_jam_rpm(10.0, 3.0);
  b.traverse.set_target_speed_mm_s(10.0);
  b.run_for(100ms);
  b.screw.set_target_output_rpm(omega);
  b.run_for(200ms);
  EXPECT_FALSE(b.rig.screw_load().jammed());
  b.traverse.set_target_speed_mm_s(5.0);
  ASSERT_TRUE(b.run_until([&] { return b.rig.screw_load().jammed(); }, 500ms));
}

TEST(MasterVsSim, BusOffAndRecoveryReachEveryDriver) {
  Bench b;
  b.boot();
  b.bus.set_state(can::BusState::kBusOff);
  b.run_for(10ms);
  b.bus.set_state(can::BusState::kErrorActive);
  b.run_for(10ms);
  ASSERT_EQ(b.screw.bus_states.size(), 2u);
  EXPECT_EQ(b.screw.bus_states[0].second, can::BusState::kBusOff);
  EXPECT_EQ(b.screw.bus_states[1].second, can::BusState::kErrorActive);
  EXPECT_EQ(b.traverse.bus_states.size(), 2u);
  EXPECT_GT(b.master.statistics().send_failures, 0u);
  EXPECT_EQ(b.master_bus->statistics().recoveries, 1u);
}

TEST(MasterVsSim, DroppedTpdosDoNotStopTheLoop) {
  Bench b;
  b.enable_both();
  b.rig.screw().set_pdo_drop_share(0.5);
  const auto before = b.screw.feedback().updates;
  b.run_for(1000ms);
  const auto got = b.screw.feedback().updates - before;
  EXPECT_GT(got, 300u);  // 1000 sent, about half dropped
  EXPECT_LT(got, 700u);
  EXPECT_GT(b.rig.screw().tpdos_dropped(), 300u);
  EXPECT_FALSE(b.screw.lost_at.has_value());
}

TEST(MasterVsSim, NodeThatResetsItselfIsUnbootedAndRebootable) {
  Bench b;
  b.boot();
  b.master.nmt(canopen::NmtCommand::kResetNode, 2);  // as if the drive power-cycled
  ASSERT_TRUE(b.run_until([&] { return !b.master.booted(2); }, 1s));
  EXPECT_EQ(b.traverse.nmt_states.back(), canopen::NmtState::kBootUp);
  b.traverse.boot.reset();
  b.master.boot_node(2, b.now);
  ASSERT_TRUE(b.run_until([&] { return b.traverse.boot.has_value(); }, 5s));
  EXPECT_TRUE(b.traverse.boot->ok());
}

// The daemon's simulation mode: the rig on its own thread, the master in real time on another.
TEST(SimRigThread, ServesAMasterInRealTime) {
  can::InProcessBus bus;
  auto master_bus = bus.open(), screw_bus = bus.open(), traverse_bus = bus.open();
  const feeder::FeederModel model = powder_a_model();
  sim::SimRig rig(*screw_bus, *traverse_bus, sim::RigConfig{}, model);
  sim::SimRigThread rig_thread(rig, 1ms);
  canopen::Master master(*master_bus, master_config());
  RecordingDrive screw(1, screw_profile()), traverse(2, traverse_profile());
  master.add_driver(screw);
  master.add_driver(traverse);
  // Real time: the guard only bounds a hang; what is asserted are the events.
  const auto guard = canopen::Clock::now() + 20s;
  auto run_until = [&](const std::function<bool()>& done) {
    while (!done() && canopen::Clock::now() < guard) {
      const auto now = canopen::Clock::now();
      master.poll(now);
      master.sync_and_write(now);
      std::this_thread::sleep_until(now + kCycle);
    }
    return done();
  };
  master.boot(canopen::Clock::now());
  ASSERT_TRUE(run_until([&] { return screw.boot && traverse.boot; }));
  ASSERT_TRUE(screw.boot->ok());
  ASSERT_TRUE(traverse.boot->ok());
  screw.enable();
  traverse.enable();
  ASSERT_TRUE(run_until([&] { return traverse.state() == ds402::State::kOperationEnabled; }));
  rig.traverse().raise_alarm(0x8611);  // fault setters are safe from another thread
  ASSERT_TRUE(run_until([&] { return traverse.state() == ds402::State::kFault; }));
  EXPECT_STREQ(traverse.alarm()->id, "AL009");
  rig_thread.stop();
}
