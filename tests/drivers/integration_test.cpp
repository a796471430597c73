// The master against two simulated ASD-A2 drives on the in-process bus, in simulated time: each
// cycle is master.poll -> master.sync_and_write -> rig.step, 2 ms apart, so every assertion is about
// protocol behaviour and none about the speed of this machine.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include "drivers/can/in_process_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/sim/sim_rig.hpp"
#include "recording_drive.hpp"
#include "tests/support/powders.hpp"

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

feeder::FeederModel powder_a_model() { return test::shipped_model("A"); }

canopen::MasterConfig master_config() {
  canopen::MasterConfig c;
  c.sync_period = kCycle;
  return c;
}

// The master produces its heartbeat; each drive consumes it and quick-stops without it (the
// traverse waits longer, as the shipped config has it).
canopen::MasterConfig failsafe_master_config() {
  canopen::MasterConfig c = master_config();
  c.master_node_id = 127;
  c.master_heartbeat_period = 100ms;
  c.drive_consumer_timeout = 300ms;
  return c;
}
asda_a2::Profile failsafe(asda_a2::Profile p, std::chrono::milliseconds consumer_timeout) {
  p.quick_stop_on_lost_master = true;
  p.master_consumer_timeout = consumer_timeout;
  return p;
}

struct Bench {
  explicit Bench(canopen::MasterConfig config = master_config(), const sim::RigConfig& rig_config = {},
                 const asda_a2::Profile& screw_p = screw_profile(),
                 const asda_a2::Profile& traverse_p = traverse_profile())
      : master_bus(bus.open()),
        screw_bus(bus.open()),
        traverse_bus(bus.open()),
        model(powder_a_model()),
        rig(*screw_bus, *traverse_bus, rig_config, model),
        master(*master_bus, config),
        screw(1, screw_p),
        traverse(2, traverse_p) {
    master.add_driver(screw);
    master.add_driver(traverse);
  }

  void cycle() {
    if (master_running) {
      master.poll(now);
      master.sync_and_write(now);
    }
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
        [&] {
          return screw.state() == ds402::State::kOperationEnabled &&
                 traverse.state() == ds402::State::kOperationEnabled;
        },
        1s));
  }
  const canopen::SdoResult& sdo(const std::function<bool()>& request, RecordingDrive& d) {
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
  bool master_running = true;  // false: the master is gone (no poll, no SYNC, no heartbeat)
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

// A boot-up the drives sent before the master's reset, received after it, starts the identity read
// early, against drives still resetting (300 ms); their real boot-up then arrives mid-read. The
// master begins again from it and boots them, instead of waiting forever (seen in the HIL suite).
TEST(MasterVsSim, AStaleBootUpBeforeTheRealOneStillBootsTheDrives) {
  canopen::MasterConfig c = master_config();
  c.sdo_timeout = 150ms;  // the early read times out once and is retried into the real boot-up
  c.sdo_retries = 2;
  Bench b(c);
  b.master.boot(b.now);
  can::Frame stale;
  stale.len = 1;  // boot-up: NMT state 0
  stale.id = 0x700 + 1;
  ASSERT_EQ(b.screw_bus->send(stale), can::SendStatus::kOk);
  stale.id = 0x700 + 2;
  ASSERT_EQ(b.traverse_bus->send(stale), can::SendStatus::kOk);
  ASSERT_TRUE(b.run_until([&] { return b.screw.boot && b.traverse.boot; }, 10s)) << "the boot never ended";
  EXPECT_TRUE(b.screw.boot->ok()) << static_cast<int>(b.screw.boot->status);
  EXPECT_TRUE(b.traverse.boot->ok()) << static_cast<int>(b.traverse.boot->status);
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
  ASSERT_TRUE(
      b.run_until([&] { return !b.traverse.emcys.empty() && b.traverse.state() == ds402::State::kFault; }, 200ms));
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
  b.traverse.set_target_speed_mm_s(10.0);             // U first: a screw turning over a standing base jams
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
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x3000, 0); }, b.screw).abort_code,
            canopen::sdo_abort::kNoObject);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x1018, 9); }, b.screw).abort_code,
            canopen::sdo_abort::kNoSubIndex);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_download(1, 0x6041, 0, 1, 2); }, b.screw).abort_code,
            canopen::sdo_abort::kReadOnly);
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

TEST(MasterVsSim, MasterHeartbeatIsProducedAndEachDrivesConsumerConfigured) {
  Bench b(failsafe_master_config(), {}, failsafe(screw_profile(), 0ms), failsafe(traverse_profile(), 400ms));
  b.boot();
  // 0x1016 sub 1: master node 127 << 16 | time; the screw has the master's default, the traverse its own.
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x1016, 1); }, b.screw).value, (127u << 16) | 300u);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(2, 0x1016, 1); }, b.traverse).value, (127u << 16) | 400u);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x6007, 0); }, b.screw).value, 3u);
  const auto sent = b.master.statistics().heartbeats_sent;
  b.run_for(1000ms);
  EXPECT_EQ(b.master.statistics().heartbeats_sent - sent, 10u);
  EXPECT_EQ(b.rig.screw().master_heartbeat_losses(), 0u);
}

TEST(MasterVsSim, DrivesQuickStopByThemselvesWhenTheMasterIsGoneAndStayStoppedUntilBooted) {
  sim::RigConfig rig;
  rig.screw.quick_stop_deceleration_rpm_s = 1000.0;  // ramps that span many cycles
  rig.traverse.quick_stop_deceleration_rpm_s = 1000.0;
  Bench b(failsafe_master_config(), rig, failsafe(screw_profile(), 300ms), failsafe(traverse_profile(), 400ms));
  b.enable_both();
  b.traverse.set_target_speed_mm_s(10.0);  // U before omega, or the screw jams
  ASSERT_TRUE(b.run_until([&] { return std::abs(b.rig.traverse().motor_rpm() - 120.0) < 0.1; }, 1s));
  b.screw.set_target_output_rpm(50.0);
  ASSERT_TRUE(b.run_until([&] { return std::abs(b.rig.screw().motor_rpm() - 50.0) < 0.1; }, 1s));
  b.master_running = false;
  const auto gone = b.now;
  std::optional<canopen::TimePoint> screw_lost, traverse_lost, screw_zero, traverse_zero;
  ASSERT_TRUE(b.run_until(
      [&] {
        const auto t = b.now - kCycle;  // the step that just ran
        if (!screw_lost && b.rig.screw().master_heartbeat_losses() > 0) screw_lost = t;
        if (!traverse_lost && b.rig.traverse().master_heartbeat_losses() > 0) traverse_lost = t;
        if (!screw_zero && screw_lost && b.rig.screw().motor_rpm() == 0.0) screw_zero = t;
        if (!traverse_zero && traverse_lost && b.rig.traverse().motor_rpm() == 0.0) traverse_zero = t;
        return screw_zero && traverse_zero;
      },
      2s));
  // The last heartbeat went out at most one period before the master stopped; the consumer fires
  // in the first step after its timeout.
  EXPECT_GE(*screw_lost - gone, 300ms - 100ms);
  EXPECT_LE(*screw_lost - gone, 300ms + kCycle);
  EXPECT_GE(*traverse_lost - gone, 400ms - 100ms);
  EXPECT_LE(*traverse_lost - gone, 400ms + kCycle);
  // Quick stop ramps: 50 rpm and 120 rpm (10 mm/s at 5 mm/rev) at 1000 rpm/s.
  EXPECT_NEAR(std::chrono::duration<double>(*screw_zero - *screw_lost).count(), 0.050, 0.0021);
  EXPECT_NEAR(std::chrono::duration<double>(*traverse_zero - *traverse_lost).count(), 0.120, 0.0021);
  EXPECT_LT(*screw_zero, *traverse_zero);
  auto ms = [&](canopen::TimePoint t) { return std::chrono::duration<double, std::milli>(t - gone).count(); };
  std::printf("master gone -> consumer fired / standstill: screw %.0f / %.0f ms, traverse %.0f / %.0f ms\n",
              ms(*screw_lost), ms(*screw_zero), ms(*traverse_lost), ms(*traverse_zero));
  for (sim::SimDrive* d : {&b.rig.screw(), &b.rig.traverse()}) {
    EXPECT_EQ(d->state(), ds402::State::kSwitchOnDisabled);
    EXPECT_EQ(d->nmt_state(), canopen::NmtState::kPreOperational);
    EXPECT_EQ(d->error_code(), 0x8130);
  }
  // The master comes back without booting them: they leave its booted set and take no targets.
  b.master_running = true;
  ASSERT_TRUE(b.run_until([&] { return !b.master.booted(1) && !b.master.booted(2); }, 1s));
  EXPECT_EQ(b.screw.nmt_states.back(), canopen::NmtState::kPreOperational);
  ASSERT_FALSE(b.screw.emcys.empty());
  EXPECT_EQ(b.screw.emcys.back().emcy.code, 0x8130);
  b.run_for(500ms);
  EXPECT_EQ(b.rig.screw().state(), ds402::State::kSwitchOnDisabled);
  EXPECT_EQ(b.rig.screw().motor_rpm(), 0.0);
  EXPECT_EQ(b.rig.traverse().motor_rpm(), 0.0);
  // Booted again, they come up disabled, still reporting why, and run only when enabled.
  b.screw.boot.reset();
  b.traverse.boot.reset();
  b.screw.disable();
  b.traverse.disable();
  b.boot();
  b.run_for(20ms);
  EXPECT_EQ(b.screw.state(), ds402::State::kSwitchOnDisabled);
  EXPECT_EQ(b.screw.feedback().error_code, 0x8130);
  b.screw.set_target_output_rpm(0.0);
  b.screw.enable();
  b.traverse.enable();
  ASSERT_TRUE(b.run_until([&] { return b.screw.state() == ds402::State::kOperationEnabled; }, 1s));
  ASSERT_TRUE(b.run_until([&] { return b.screw.feedback().error_code == 0; }, 100ms));
  ASSERT_TRUE(b.run_until([&] { return std::abs(b.rig.traverse().motor_rpm() - 120.0) < 0.1; }, 1s));
  b.screw.set_target_output_rpm(20.0);
  ASSERT_TRUE(b.run_until([&] { return std::abs(b.rig.screw().motor_rpm() - 20.0) < 0.1; }, 1s));
}

// ---- drive identity (0x1018, 0x1008) ----------------------------------------------------------

namespace {

constexpr std::uint32_t kScrewSerial = 0x5C0001;
constexpr std::uint32_t kTraverseSerial = 0x7A0002;

asda_a2::Profile expecting(asda_a2::Profile p, std::uint32_t serial) {
  p.expected_identity = canopen::ExpectedIdentity{asda_a2::kDeltaVendorId, asda_a2::kProductCode, serial};
  return p;
}

sim::RigConfig rig_with_serials(std::uint32_t screw_serial, std::uint32_t traverse_serial) {
  sim::RigConfig r;
  r.screw.node_id = 1;
  r.screw.serial_number = screw_serial;
  r.screw.device_name = "ASDA-A2 simulated screw drive";
  r.traverse.node_id = 2;
  r.traverse.serial_number = traverse_serial;
  return r;
}

}  // namespace

TEST(MasterVsSim, MatchingIdentityBootsAndEnablesAndIsReported) {
  Bench b(master_config(), rig_with_serials(kScrewSerial, kTraverseSerial), expecting(screw_profile(), kScrewSerial),
          expecting(traverse_profile(), kTraverseSerial));
  b.enable_both();
  const canopen::NodeIdentity& screw = b.screw.boot->identity;
  EXPECT_EQ(screw.vendor_id, 0x000001DDu);
  EXPECT_EQ(screw.product_code, asda_a2::kProductCode);
  EXPECT_EQ(screw.revision, 1u);
  EXPECT_EQ(screw.serial_number, kScrewSerial);
  // 0x1008 came by segmented upload, whole.
  EXPECT_STREQ(screw.device_name.data(), "ASDA-A2 simulated screw drive");
  EXPECT_EQ(b.traverse.boot->identity.serial_number, kTraverseSerial);
  EXPECT_EQ(b.master.identity(2).serial_number, kTraverseSerial);
}

// Both drives are ASD-A2s: with the node IDs swapped (P3-00 set the other way round), only the
// serials tell them apart. Neither is configured, started or enabled.
TEST(MasterVsSim, SwappedSerialsRefuseToBootNamingExpectedAndFound) {
  Bench b(master_config(), rig_with_serials(kTraverseSerial, kScrewSerial), expecting(screw_profile(), kScrewSerial),
          expecting(traverse_profile(), kTraverseSerial));
  b.master.boot(b.now);
  ASSERT_TRUE(b.run_until([&] { return b.screw.boot && b.traverse.boot; }, 10s));
  EXPECT_EQ(b.screw.boot->status, canopen::BootStatus::kIdentityMismatch);
  EXPECT_EQ(b.screw.boot->index, 0x1018);
  EXPECT_EQ(b.screw.boot->sub, 4);
  EXPECT_EQ(b.screw.boot->written, kScrewSerial);
  EXPECT_EQ(b.screw.boot->read_back, kTraverseSerial);
  EXPECT_EQ(b.screw.boot->identity.serial_number, kTraverseSerial);
  EXPECT_EQ(b.traverse.boot->status, canopen::BootStatus::kIdentityMismatch);
  EXPECT_EQ(b.traverse.boot->read_back, kScrewSerial);
  EXPECT_FALSE(b.master.booted(1));
  EXPECT_FALSE(b.master.booted(2));
  // Nothing was written to the wrong drives: no heartbeat configured, still pre-operational.
  EXPECT_EQ(b.rig.screw().nmt_state(), canopen::NmtState::kPreOperational);
  EXPECT_EQ(b.sdo([&] { return b.master.sdo_upload(1, 0x1017, 0); }, b.screw).value, 0u);
  b.screw.enable();
  b.traverse.enable();
  b.run_for(500ms);
  EXPECT_NE(b.rig.screw().state(), ds402::State::kOperationEnabled);
  EXPECT_NE(b.rig.traverse().state(), ds402::State::kOperationEnabled);
}

TEST(MasterVsSim, WrongProductCodeRefusesToBoot) {
  sim::RigConfig rig = rig_with_serials(kScrewSerial, kTraverseSerial);
  rig.traverse.product_code = 0x000B3000;  // another drive model on the traverse's node
  Bench b(master_config(), rig, expecting(screw_profile(), kScrewSerial),
          expecting(traverse_profile(), kTraverseSerial));
  b.master.boot(b.now);
  ASSERT_TRUE(b.run_until([&] { return b.screw.boot && b.traverse.boot; }, 10s));
  EXPECT_TRUE(b.screw.boot->ok()) << canopen::to_string(b.screw.boot->status);
  EXPECT_EQ(b.traverse.boot->status, canopen::BootStatus::kIdentityMismatch);
  EXPECT_EQ(b.traverse.boot->sub, 2);
  EXPECT_EQ(b.traverse.boot->written, asda_a2::kProductCode);
  EXPECT_EQ(b.traverse.boot->read_back, 0x000B3000u);
  EXPECT_STREQ(canopen::identity_field_name(b.traverse.boot->sub), "product code");
  EXPECT_FALSE(b.master.booted(2));
}

// A node that sends its boot-up but answers no SDO: the first identity read times out after its
// retries, and the boot fails naming the object and the SDO abort code.
TEST(MasterVsSim, NodeThatDoesNotAnswerTheIdentityFailsTheBootWithTheSdoError) {
  Bench b(master_config(), rig_with_serials(kScrewSerial, kTraverseSerial), expecting(screw_profile(), kScrewSerial),
          expecting(traverse_profile(), kTraverseSerial));
  b.rig.screw().set_sdo_muted(true);
  b.master.boot(b.now);
  ASSERT_TRUE(b.run_until([&] { return b.screw.boot && b.traverse.boot; }, 10s));
  EXPECT_EQ(b.screw.boot->status, canopen::BootStatus::kIdentityUnreadable);
  EXPECT_EQ(b.screw.boot->index, 0x1018);
  EXPECT_EQ(b.screw.boot->sub, 1);
  EXPECT_EQ(b.screw.boot->abort_code, canopen::sdo_abort::kTimeout);
  EXPECT_EQ(b.master.statistics().sdo_timeouts, 1u + static_cast<unsigned>(b.master.config().sdo_retries));
  EXPECT_TRUE(b.traverse.boot->ok());
}

// A node that acknowledges every write but keeps its own value (as a drive that clamps or ignores
// an object would): the master's read-back fails the boot and names the object.
TEST(MasterVsSim, VerifiedWriteThatDoesNotStickFailsTheBoot) {
  can::InProcessBus bus;
  auto master_bus = bus.open(), node_bus = bus.open();
  canopen::Master master(*master_bus, failsafe_master_config());
  RecordingDrive drive(5, screw_profile());
  master.add_driver(drive);
  canopen::TimePoint now{std::chrono::seconds(1000)};
  master.boot(now);
  for (int i = 0; i < 1000 && !drive.boot; ++i) {
    master.poll(now);
    can::Frame f;
    while (node_bus->receive(f)) {
      if (const auto nmt = canopen::decode_nmt(f); nmt && nmt->command == canopen::NmtCommand::kResetCommunication) {
        node_bus->send(canopen::encode_heartbeat(5, canopen::NmtState::kBootUp));
      } else if (const auto sdo = canopen::decode_sdo(f, 5, false)) {
        if (sdo->command == canopen::SdoCommand::kDownloadRequest) {
          node_bus->send(canopen::encode_sdo_download_response(5, sdo->index, sdo->sub));
        } else if (sdo->command == canopen::SdoCommand::kUploadRequest) {
          node_bus->send(canopen::encode_sdo_upload_expedited(5, sdo->index, sdo->sub, 0, 4));
        }
      }
    }
    now += kCycle;
  }
  ASSERT_TRUE(drive.boot.has_value());
  EXPECT_EQ(drive.boot->status, canopen::BootStatus::kVerificationFailed);
  EXPECT_EQ(drive.boot->index, 0x1016);
  EXPECT_EQ(drive.boot->sub, 1);
  EXPECT_EQ(drive.boot->written, (127u << 16) | 300u);
  EXPECT_EQ(drive.boot->read_back, 0u);
}

// A server that answers every request twice, as one does when a request it was slow to answer is
// sent again: the second answer arrives during the next transfer and names another object. The
// master drops it (counted) instead of aborting the transfer in progress, so the boot and later
// uploads end with the right values.
TEST(Master, LateAnswersAboutAnotherObjectAreDroppedNotTakenForTheTransferInProgress) {
  can::InProcessBus bus;
  auto master_bus = bus.open(), node_bus = bus.open();
  canopen::Master master(*master_bus, failsafe_master_config());
  RecordingDrive drive(5, screw_profile());
  master.add_driver(drive);
  std::map<std::pair<std::uint16_t, std::uint8_t>, std::uint32_t> objects{{{0x1018, 1}, 0x1DDu}, {{0x1000, 0}, 0x192u}};
  auto serve = [&] {
    can::Frame f;
    while (node_bus->receive(f)) {
      if (const auto nmt = canopen::decode_nmt(f)) {
        if (nmt->command == canopen::NmtCommand::kResetCommunication) {
          node_bus->send(canopen::encode_heartbeat(5, canopen::NmtState::kBootUp));
        } else if (nmt->command == canopen::NmtCommand::kStart) {
          node_bus->send(canopen::encode_heartbeat(5, canopen::NmtState::kOperational));
        }
      } else if (const auto sdo = canopen::decode_sdo(f, 5, false)) {
        for (int copy = 0; copy < 2; ++copy) {
          if (sdo->command == canopen::SdoCommand::kDownloadRequest) {
            objects[{sdo->index, sdo->sub}] = sdo->value;
            node_bus->send(canopen::encode_sdo_download_response(5, sdo->index, sdo->sub));
          } else if (sdo->command == canopen::SdoCommand::kUploadRequest) {
            node_bus->send(
                canopen::encode_sdo_upload_expedited(5, sdo->index, sdo->sub, objects[{sdo->index, sdo->sub}], 4));
          }
        }
      }
    }
  };
  canopen::TimePoint now{std::chrono::seconds(1000)};
  auto run_until = [&](const std::function<bool()>& done) {
    for (int i = 0; i < 2000 && !done(); ++i) {
      master.poll(now);
      serve();
      now += kCycle;
    }
    return done();
  };
  master.boot(now);
  ASSERT_TRUE(run_until([&] { return drive.boot.has_value(); }));
  ASSERT_TRUE(drive.boot->ok()) << canopen::to_string(drive.boot->status);
  ASSERT_TRUE(master.sdo_upload(5, 0x1018, 1));
  ASSERT_TRUE(master.sdo_upload(5, 0x1000, 0));
  ASSERT_TRUE(run_until([&] { return drive.sdo_results.size() >= 2; }));
  EXPECT_TRUE(drive.sdo_results[0].ok());
  EXPECT_EQ(drive.sdo_results[0].value, 0x1DDu);
  EXPECT_TRUE(drive.sdo_results[1].ok());
  EXPECT_EQ(drive.sdo_results[1].value, 0x192u);
  EXPECT_GT(master.statistics().stale_sdo_answers, 0u);
}

TEST(Master, RefusesADriverOnItsOwnNodeIdOrAConsumerTimeoutItsHeartbeatCannotKeep) {
  can::InProcessBus bus;
  auto master_bus = bus.open();
  canopen::Master master(*master_bus, failsafe_master_config());
  RecordingDrive own(127, screw_profile());
  EXPECT_THROW(master.add_driver(own), std::invalid_argument);
  RecordingDrive too_short(1, failsafe(screw_profile(), 100ms));
  EXPECT_THROW(master.add_driver(too_short), std::invalid_argument);
}

// Each simulated drive's endpoint drops the other drive's frames (afsd-sim-drive wakes only for its
// own): the screw's statistics count the master's frames, not the traverse's.
TEST(SimRig, EachDriveIgnoresTheOtherDrivesFrames) {
  can::InProcessBus bus;
  auto master_bus = bus.open(), screw_bus = bus.open(), traverse_bus = bus.open();
  const feeder::FeederModel model = powder_a_model();
  sim::SimRig rig(*screw_bus, *traverse_bus, sim::RigConfig{}, model);
  const canopen::NodeId screw_id = sim::RigConfig{}.screw.node_id;
  const canopen::NodeId traverse_id = sim::RigConfig{}.traverse.node_id;
  ASSERT_NE(screw_id, traverse_id);
  can::Frame f;
  f.len = 1;
  for (std::uint32_t id : {0x180u + traverse_id, 0x700u + traverse_id, 0x600u + traverse_id, 0x200u + traverse_id}) {
    f.id = id;
    master_bus->send(f);
  }
  f.id = 0x600u + screw_id;
  master_bus->send(f);
  can::Frame got;
  ASSERT_TRUE(screw_bus->receive(got));
  EXPECT_EQ(got.id, 0x600u + screw_id);
  EXPECT_FALSE(screw_bus->receive(got));
  // The traverse hears its own four and not the screw's SDO.
  int traverse_frames = 0;
  while (traverse_bus->receive(got)) {
    EXPECT_EQ(got.id & 0x7F, traverse_id);
    ++traverse_frames;
  }
  EXPECT_EQ(traverse_frames, 4);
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
