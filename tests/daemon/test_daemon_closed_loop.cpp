// afsd-feederd as a real process, steered with afsd-cmd and observed with afsd-monitor --json over
// real DDS: the closed-loop scenarios of issue 4. Built twice:
//   test_daemon_closed_loop (integration): can.interface sim, the drives simulated in-process;
//   test_daemon_hil (hil, AFSD_DAEMON_HIL): inside User-Mode Linux on real vcan0, the drives in a
//   separate afsd-sim-drive process, plus a bus-off.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

#include "daemon/alarm_codes.hpp"
#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/canopen/protocol.hpp"
#include "models/feeder/feeder_model.hpp"
#include "tests/support/daemon_fixture.hpp"
#include "tests/support/powders.hpp"

namespace {

using namespace afsd::test;
namespace fs = std::filesystem;
using nlohmann::json;
namespace alarm_code = afsd::daemon::alarm_code;

const afsd::feeder::FeederModel kModelA = shipped_model("A");

TEST_F(Daemon, UDropPullsOmegaDownAndRfStaysInsideTheMargin) {
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "100", "--u-mm-s", "20"});
  ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(100.0), 20.0)) << "the screw never reached 100 rpm";
  sleep_s(1.0);
  ok({"set", "--u-mm-s", "5"});
  const double limit_at_5 = 0.8 * kModelA.omega_jam_rpm(5.0, 3.0);
  EXPECT_TRUE(wait_for_sample(
      "setpoint",
      [&](const json& s) {
        return s["u_asked_mm_s"].get<double>() == 5.0 && omega_measured_near(limit_at_5, 0.5)(s) &&
               std::abs(s["u_measured_mm_s"].get<double>() - 5.0) < 0.05;
      },
      20.0))
      << "omega never settled at the limit for 5 mm/s";
  const auto samples = samples_after(1.0);
  const auto setpoints = of_topic(samples, "setpoint");
  ASSERT_GT(setpoints.size(), 100u);

  bool reached_100 = false;
  bool saw_drop = false;
  for (const auto& s : setpoints) {
    reached_100 |= std::abs(s["omega_measured_rpm"].get<double>() - 100.0) < 1.0;
    if (s["u_asked_mm_s"].get<double>() == 5.0) {
      saw_drop = true;
      // The sample is one cycle: the asked U and the command it produced.
      EXPECT_LE(s["omega_cmd_rpm"].get<double>(), limit_at_5 + 1e-6) << s.dump();
    }
  }
  EXPECT_TRUE(reached_100);
  ASSERT_TRUE(saw_drop);
  // Measured RF (from measured omega and U) stays below (1 - margin) RF_crit throughout; the drives
  // report velocity in 0.1 rpm, hence the small allowance.
  for (const auto& p : of_topic(samples, "prediction")) {
    if (p["rf"].is_null()) continue;
    EXPECT_LE(p["rf"].get<double>(), 0.8 * 5.0 * 1.01) << p.dump();
  }
  const auto& last = setpoints.back();
  EXPECT_NEAR(last["omega_measured_rpm"].get<double>(), limit_at_5, 0.5);
  EXPECT_NEAR(last["u_measured_mm_s"].get<double>(), 5.0, 0.05);
  EXPECT_EQ(last["clamp_reason"], "jam_margin");
}

#ifndef AFSD_DAEMON_HIL
TEST_F(Daemon, OmegaBeyondTheBoundaryIsClampedWithTheReason) {
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "110", "--u-mm-s", "10"});
  ASSERT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) { return s["omega_asked_rpm"].get<double>() == 110.0 && s["clamp_reason"] == "jam_margin"; },
      30.0))
      << "the asked 110 rpm never reached the monitor clamped";
  const auto setpoints = of_topic(samples_after(1.0), "setpoint");
  ASSERT_FALSE(setpoints.empty());
  const auto& last = setpoints.back();
  EXPECT_EQ(last["clamp_reason"], "jam_margin");
  EXPECT_DOUBLE_EQ(last["omega_asked_rpm"].get<double>(), 110.0);
  EXPECT_NEAR(last["omega_cmd_rpm"].get<double>(), 0.8 * kModelA.omega_jam_rpm(10.0, 3.0), 1e-6);
  // The boundary it enforced goes out with the setpoint (bench/soak.sh checks omega against it).
  EXPECT_NEAR(last["omega_limit_rpm"].get<double>(), 0.8 * kModelA.omega_jam_rpm(10.0, 3.0), 1e-6);
}

#endif

// The operator tells the daemon a wider gap than the rig has (the simulated rig keeps the config's
// 3 mm): the daemon allows a speed that jams the real gap. The jam is detected from the torque,
// cleared by the manoeuvre, and feeding resumes at the reduced speed.
TEST_F(Daemon, ForcedJamIsDetectedClearedAndFeedingResumes) {
  set("jam.resume_factor", 0.5);
  start();
  start_monitor();
  ok({"gap", "--gap-mm", "6"});
  ok({"enable"});
  ok({"set", "--omega-rpm", "100", "--u-mm-s", "10"});
  EXPECT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) {
        return s["clamp_reason"] == "jam_resume_cap" &&
               std::abs(s["omega_measured_rpm"].get<double>() - s["omega_cmd_rpm"].get<double>()) < 0.5;
      },
      30.0))
      << "feeding never resumed at the capped speed";
  const auto samples = samples_after(2.0);  // and it stays there
  bool detected = false;
  bool cleared = false;
  for (const auto& a : of_topic(samples, "alarm")) {
    detected |= a["code"].get<std::uint32_t>() == alarm_code::kJamDetected;
    cleared |= a["code"].get<std::uint32_t>() == alarm_code::kJamCleared;
    EXPECT_NE(a["code"].get<std::uint32_t>(), alarm_code::kJamLockedOut) << "locked out: " << a.dump();
  }
  EXPECT_TRUE(detected);
  EXPECT_TRUE(cleared);
  bool clearing_seen = false;
  bool reversed = false;
  for (const auto& s : of_topic(samples, "setpoint")) {
    clearing_seen |= s["clamp_reason"] == "jam_clearing";
    reversed |= s["omega_measured_rpm"].get<double>() < -10.0;
  }
  EXPECT_TRUE(clearing_seen);
  EXPECT_TRUE(reversed);
  // Resumed at half the speed at the jam, which the real 3 mm gap carries: no further jam.
  const auto last = of_topic(samples, "setpoint").back();
  EXPECT_EQ(last["clamp_reason"], "jam_resume_cap");
  EXPECT_NEAR(last["omega_measured_rpm"].get<double>(), last["omega_cmd_rpm"].get<double>(), 0.5);
  EXPECT_GT(last["omega_cmd_rpm"].get<double>(), 20.0);
  EXPECT_LT(last["omega_cmd_rpm"].get<double>(), 0.8 * kModelA.omega_jam_rpm(10.0, 3.0));
  EXPECT_TRUE(last["enabled"].get<bool>());
  int jams = 0;
  for (const auto& a : of_topic(samples, "alarm")) jams += a["code"].get<std::uint32_t>() == alarm_code::kJamDetected;
  EXPECT_EQ(jams, 1);
}

// An overcurrent trip (AL001, EMCY 0x2310) of the screw drive while it turns backwards to clear a jam
// is no jam: a safe stop, and a lock-out so that the next enable cannot resume the manoeuvre (found by
// bench/soak.sh: the jam supervisor reset the fault and went on turning the screw).
TEST_F(Daemon, ADriveFaultOtherThanOverloadWhileClearingAJamSafeStopsAndLocksOut) {
  // Backwards for 20 s (3600 deg at 30 rpm), so the trip lands in the manoeuvre also in a guest that
  // stalls for seconds (bench/hil-busy.sh: the default 2 s were over before afsd-cmd set returned).
  set("jam.reverse_angle_deg", 3600.0);
  start();
  start_monitor();
  ok({"gap", "--gap-mm", "6"});  // the simulated rig keeps 3 mm: a speed that jams it
  ok({"enable"});
  const std::size_t before_set = monitor_samples().size();
  ok({"set", "--omega-rpm", "100", "--u-mm-s", "10"});
  ASSERT_TRUE(wait_for_sample_from(
      before_set, "setpoint",
      [](const json& s) {
        return s["clamp_reason"] == "jam_clearing" && s["omega_measured_rpm"].get<double>() < -10.0;
      },
      30.0))
      << "the screw never turned backwards to clear a jam";
  const std::size_t tripped_at = monitor_samples().size();
  sim("alarm 1 0x2310");
  ASSERT_TRUE(wait_for_sample_from(
      tripped_at, "setpoint", [](const json& s) { return s["lifecycle"] == "safe_stop" && !s["enabled"].get<bool>(); },
      20.0))
      << "no safe stop after the screw drive's overcurrent while clearing";
  ASSERT_TRUE(wait_for_sample_from(
      tripped_at, "alarm", [](const json& a) { return a["code"].get<std::uint32_t>() == alarm_code::kJamLockedOut; },
      20.0))
      << "no jam lock-out";
  const auto refused = cmd({"enable"});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("jam lock-out"), std::string::npos) << refused.err << refused.out;
  // Once safe-stopped, no more clearing (the manoeuvre's setpoints before the trip reached the daemon are allowed).
  const std::vector<json> seen = monitor_samples();
  bool stopped = false;
  for (std::size_t i = tripped_at; i < seen.size(); ++i) {
    if (seen[i]["topic"] != "setpoint") continue;
    stopped |= seen[i]["lifecycle"] == "safe_stop";
    if (stopped) {
      EXPECT_NE(seen[i]["clamp_reason"], "jam_clearing") << "cleared on after the trip: " << seen[i].dump();
    }
  }
  ok({"gap", "--gap-mm", "3"});
  ok({"clear-jam"});
  ok({"enable"});
  ok({"set", "--omega-rpm", "20", "--u-mm-s", "10"});
  EXPECT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) {
        return s["lifecycle"] == "running" && s["enabled"].get<bool>() && s["omega_measured_rpm"].get<double>() > 15.0;
      },
      20.0))
      << "the screw did not feed again after clear-jam and enable";
}

TEST_F(Daemon, LostHeartbeatSafeStopsWithinTheTimeoutPlusOnePeriod) {
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "40", "--u-mm-s", "10"});
  ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(40.0), 20.0)) << "the screw never reached 40 rpm";
  const std::size_t before_silence = monitor_samples().size();
  sim("heartbeat 2 off");
  EXPECT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) {
        return s["clamp_reason"] == "fault" && s["omega_cmd_rpm"].get<double>() == 0.0 && !s["enabled"].get<bool>();
      },
      10.0))
      << "no safe stop";
  // The alarm comes on a topic of its own, so it may reach the monitor after the safe stop's
  // setpoint: seconds after it from a stalled guest (bench/hil-busy.sh found it so).
  EXPECT_TRUE(wait_for_sample_from(
      before_silence, "alarm",
      [](const json& a) {
        return a["code"].get<std::uint32_t>() == alarm_code::kHeartbeatLost && a["active"].get<bool>();
      },
      20.0))
      << "no lost-heartbeat alarm";
  const auto samples = samples_after(0.5);
  bool lost = false;
  for (const auto& a : of_topic(samples, "alarm")) {
    // Raised ones only: a cleared one ("cleared") follows when a stalled guest's heartbeats resume.
    if (a["code"].get<std::uint32_t>() != alarm_code::kHeartbeatLost || !a["active"].get<bool>()) continue;
    lost = true;
    // "none for X ms": the master noticed within heartbeat_consumer_timeout_ms + one loop period.
    const std::string message = a["message"];
    const double silent_ms = std::stod(message.substr(message.find("none for ") + 9));
    // Under User-Mode Linux the guest's own scheduling adds to it; the strict bound is checked in the
    // in-process variant of this test.
    EXPECT_LE(silent_ms, heartbeat_timeout_ms_ + loop_period_ms_ + 0.5 + (kHil ? 50.0 : 0.0)) << message;
    EXPECT_GE(silent_ms, heartbeat_timeout_ms_) << message;
  }
  EXPECT_TRUE(lost);
  const auto last = of_topic(samples, "setpoint").back();
  EXPECT_EQ(last["clamp_reason"], "fault");
  EXPECT_EQ(last["omega_cmd_rpm"].get<double>(), 0.0);
  EXPECT_FALSE(last["enabled"].get<bool>());
  // Enabling is refused while the heartbeat is still missing.
  const auto refused = cmd({"enable"});
  EXPECT_EQ(refused.exit_code, 1) << refused.err;
  EXPECT_NE(refused.err.find("safe stop"), std::string::npos) << refused.err;
}

// The screw drive stops hearing the daemon's heartbeat (as when the daemon hangs, seen from one
// drive): it quick-stops by itself and leaves NMT operational; the daemon notices, safe-stops instead
// of driving on, and the operator's enable boots the drive again.
TEST_F(Daemon, DriveThatMissesTheDaemonsHeartbeatStopsByItselfAndIsBootedAgainOnEnable) {
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "50", "--u-mm-s", "10"});
  ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(50.0), 20.0)) << "the screw never reached 50 rpm";
  const std::size_t before_silence = monitor_samples().size();
  sim("master-heartbeat 1 off");
  EXPECT_TRUE(wait_for_sample_from(
      before_silence, "alarm",
      [](const json& a) {
        return a["code"].get<std::uint32_t>() == alarm_code::kDriveNotOperational && a["active"].get<bool>() &&
               a["source"] == "screw";
      },
      20.0))
      << "the daemon did not notice the screw drive left operational";
  EXPECT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) {
        return s["clamp_reason"] == "fault" && !s["enabled"].get<bool>() && s["u_measured_mm_s"].get<double>() == 0.0;
      },
      20.0))
      << "no safe stop";
  sim("master-heartbeat 1 on");
  enable_once_the_fault_is_gone(30.0);
  ok({"set", "--omega-rpm", "30", "--u-mm-s", "10"});
  EXPECT_TRUE(wait_for_sample("setpoint", omega_measured_near(30.0, 0.5), 30.0)) << "the screw never ran again";
  const auto samples = samples_after(0.5);
  bool heartbeat_error = false;
  for (const auto& a : of_topic(samples, "alarm"))
    heartbeat_error |= a["code"].get<int>() == 0x8130 && a["source"] == "screw";
  EXPECT_TRUE(heartbeat_error) << "no EMCY 0x8130 (AL180) from the screw drive";
  // The enable booted the screw drive a second time.
  const std::string log = read_text(dir_ / "daemon.err");
  EXPECT_NE(log.find("screw drive (node 1) booted after"), log.rfind("screw drive (node 1) booted after")) << log;
}

#ifndef AFSD_DAEMON_HIL
// A drive fault (the traverse trips with AL001): a safe stop; the operator's enable resets the fault
// (only a fault reset can tell whether its cause is gone) and the drive runs again. bench/soak.sh found
// the enable refused for ever instead, the drive's Fault state counted as a cause still present.
TEST_F(Daemon, DriveFaultSafeStopsAndTheOperatorsEnableResetsIt) {
  feed_then_trip_the_traverse();
  ASSERT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) {
        return s["lifecycle"] == "safe_stop" && s["clamp_reason"] == "fault" && !s["enabled"].get<bool>();
      },
      20.0))
      << "no safe stop";
  ok({"enable"});
  // The traverse that tripped runs again. (The screw may have to clear a jam first: the traverse
  // stopped at once while the screw ran down, so the simulated powder packs the gap.)
  EXPECT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) {
        return s["lifecycle"] == "running" && s["enabled"].get<bool>() &&
               std::abs(s["u_measured_mm_s"].get<double>() - 10.0) < 0.5;
      },
      20.0))
      << "the traverse did not run again";
  bool tripped = false;
  for (const auto& a : of_topic(samples_after(0.5), "alarm")) tripped |= a["code"].get<int>() == 0x2310;
  EXPECT_TRUE(tripped) << "no EMCY 0x2310 (AL001) from the traverse drive";
}

TEST_F(Daemon, InvalidCommandsAreRejectedWithAnAlarmAndChangeNothing) {
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "30", "--u-mm-s", "10"});
  const auto too_fast = cmd({"set", "--omega-rpm", "500"});
  EXPECT_EQ(too_fast.exit_code, 1);
  EXPECT_NE(too_fast.err.find("omega_target_rpm"), std::string::npos) << too_fast.err;
  EXPECT_NE(too_fast.err.find("allowed 0 <= value <= 120 rpm"), std::string::npos) << too_fast.err;
  const auto gap_while_feeding = cmd({"gap", "--gap-mm", "2"});
  EXPECT_EQ(gap_while_feeding.exit_code, 1);
  EXPECT_NE(gap_while_feeding.err.find("gap_mm"), std::string::npos) << gap_while_feeding.err;
  const auto unknown_powder = cmd({"powder", "Q"});
  EXPECT_EQ(unknown_powder.exit_code, 1);
  EXPECT_NE(unknown_powder.err.find("powder_name"), std::string::npos) << unknown_powder.err;
  // The replies came; their alarms travel on their own topic.
  EXPECT_TRUE(wait_for(
      [](const std::vector<json>& seen) {
        return std::count_if(seen.begin(), seen.end(), [](const json& a) {
                 return a["topic"] == "alarm" && a["code"].get<std::uint32_t>() == alarm_code::kCommandRejected;
               }) >= 3;
      },
      20.0));
  const auto samples = samples_after(0.5);
  int rejections = 0;
  for (const auto& a : of_topic(samples, "alarm")) {
    if (a["code"].get<std::uint32_t>() == alarm_code::kCommandRejected) ++rejections;
  }
  EXPECT_EQ(rejections, 3);
  const auto last = of_topic(samples, "setpoint").back();
  EXPECT_DOUBLE_EQ(last["omega_asked_rpm"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(last["gap_mm"].get<double>(), 3.0);
}

// The simulated drives as ones with their node IDs swapped: the screw's node answers the serial the
// config gives the traverse and vice versa. The daemon enables neither, names node, role, expected
// and found in alarm 0xA017 and exits failed.
TEST_F(Daemon, SwappedDrivesByTheirSerialsAreNotEnabled) {
  set("canopen.screw_expected_serial_number", 2);
  set("canopen.traverse_expected_serial_number", YAML::Load("0x1"));
  write_config();
  const auto r = run_process({kBin + "/afsd-feederd", "--config", config()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("0xA017"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("node 1 is not the screw drive: serial number expected 0x00000002, found 0x00000001"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("node 2 is not the traverse drive: serial number expected 0x00000001, found 0x00000002"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("] ready:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Operation Enabled"), std::string::npos) << r.err;
}

#endif

#ifdef AFSD_DAEMON_HIL
// One line of afsd-sim-drive's event log: "[T] screw: standstill (step 1.9 ms)", T in CLOCK_MONOTONIC
// seconds, each event found by one step of the drives (tools/afsd_sim_drive.cpp).
struct SimEvent {
  double t_s;
  std::string text;
  // The number after `label` in the text ("step " -> 1.9); NaN when it is not there.
  double number_after(const std::string& label) const {
    const auto at = text.find(label);
    return at == std::string::npos ? std::nan("") : std::stod(text.substr(at + label.size()));
  }
};

std::vector<SimEvent> sim_events(const fs::path& log) {
  std::vector<SimEvent> events;
  std::istringstream in(read_text(log));
  for (std::string line; std::getline(in, line);) {
    const auto close = line.find("] ");
    if (line.empty() || line[0] != '[' || close == std::string::npos) continue;
    events.push_back({std::stod(line.substr(1, close - 1)), line.substr(close + 2)});
  }
  return events;
}

// The first event at or after `from_s` whose text starts with `prefix`.
std::optional<SimEvent> first_event(const std::vector<SimEvent>& events, double from_s, const std::string& prefix) {
  for (const auto& e : events) {
    if (e.t_s >= from_s && e.text.rfind(prefix, 0) == 0) return e;
  }
  return std::nullopt;
}

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
#endif

TEST_F(Daemon, SigtermStopsScrewFirstThenTraverseThenDisablesTheDrives) {
  // Slow drives, so the sequence spans many telemetry samples.
  set("simulation.acceleration_limit_rpm_s", 300.0);
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "60", "--u-mm-s", "20"});
  ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(60.0), 20.0)) << "the screw never reached 60 rpm";
#ifdef AFSD_DAEMON_HIL
  // The order from afsd-sim-drive's own log, each event stamped by the drives' step that saw it:
  // telemetry is best-effort, and a guest that stalls while the daemon exits loses its last samples.
  const double sigterm_s = monotonic_s();
  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait(), 0);
  const auto events = sim_events(dir_ / "sim.err");
  const auto screw_standstill = first_event(events, sigterm_s, "screw: standstill");
  const auto traverse_standstill = first_event(events, sigterm_s, "traverse: standstill");
  ASSERT_TRUE(screw_standstill && traverse_standstill) << read_text(dir_ / "sim.err");
  EXPECT_LE(screw_standstill->t_s, traverse_standstill->t_s) << read_text(dir_ / "sim.err");
  const auto traverse_disabled = first_event(events, sigterm_s, "traverse: CiA 402 switch on disabled");
  ASSERT_TRUE(traverse_disabled) << read_text(dir_ / "sim.err");
  EXPECT_GE(traverse_disabled->t_s, traverse_standstill->t_s) << read_text(dir_ / "sim.err");
#else
  const std::size_t before_stop = monitor_samples().size();
  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait(), 0);
  // Its last samples, both drives at rest and disabled, may reach the monitor after it has exited.
  EXPECT_TRUE(wait_for_sample_from(
      before_stop, "setpoint",
      [](const json& s) {
        return !s["enabled"].get<bool>() && std::abs(s["omega_measured_rpm"].get<double>()) < 0.5 &&
               std::abs(s["u_measured_mm_s"].get<double>()) < 0.01;
      },
      20.0))
      << "no sample with both drives at rest";
  const auto samples = samples_after(0.5);
  std::int64_t screw_stopped = -1;
  std::int64_t traverse_stopped = -1;
  bool stop_began = false;
  for (const auto& s : of_topic(samples, "setpoint")) {
    if (!stop_began) {
      stop_began = !s["enabled"].get<bool>() && s["omega_measured_rpm"].get<double>() > 1.0;
      continue;
    }
    const auto cycle = s["cycle"].get<std::int64_t>();
    if (screw_stopped < 0 && std::abs(s["omega_measured_rpm"].get<double>()) < 0.5) screw_stopped = cycle;
    if (traverse_stopped < 0 && std::abs(s["u_measured_mm_s"].get<double>()) < 0.01) traverse_stopped = cycle;
  }
  ASSERT_TRUE(stop_began);
  ASSERT_GE(screw_stopped, 0);
  ASSERT_GE(traverse_stopped, 0);
  EXPECT_LE(screw_stopped, traverse_stopped);
#endif
  const std::string log = read_text(dir_ / "daemon.err");
  EXPECT_NE(log.find("screw drive: operation enabled -> switch on disabled"), std::string::npos) << log;
  EXPECT_NE(log.find("stopped: drives disabled"), std::string::npos) << log;
  daemon_.reset();
}

#ifndef AFSD_DAEMON_HIL
// SIGHUP reloads a file that validates (new parameters reach the loop) and refuses one that does not.
TEST_F(Daemon, SighupReloadsOnlyAValidFile) {
  start();
  start_monitor();
  const std::size_t before_reload = monitor_samples().size();
  set("control.jam_margin_fraction", 0.3);
  reload();
  // The valid file's configuration and model reach the monitor (seconds late on a loaded machine:
  // a fixed wait here saw neither) ...
  ASSERT_TRUE(wait_for_sample_from(
      before_reload, "configuration",
      [](const json& c) { return std::abs(c["jam_margin_fraction"].get<double>() - 0.3) < 1e-12; }, 30.0))
      << "the valid file's configuration never reached the monitor";
  ASSERT_TRUE(wait_for_sample_from(
      before_reload, "prediction", [](const json& p) { return p["model_version"].get<int>() == 2; }, 30.0))
      << "the valid file's model never reached the monitor";
  // ... and the invalid one, refused (reload() has seen READY=1 again), changes neither.
  set("control.jam_margin_fraction", 3.0);
  reload();
  const auto samples = samples_after(2.0);
  const auto configurations = of_topic(samples, "configuration");
  ASSERT_FALSE(configurations.empty());
  EXPECT_DOUBLE_EQ(configurations.back()["jam_margin_fraction"].get<double>(), 0.3);
  EXPECT_EQ(of_topic(samples, "prediction").back()["model_version"].get<int>(), 2);
  const std::string log = read_text(dir_ / "daemon.err");
  EXPECT_NE(log.find("reloaded"), std::string::npos) << log;
  EXPECT_NE(log.find("reload refused, the running config stays"), std::string::npos) << log;
  EXPECT_NE(log.find("control.jam_margin_fraction: 3 is out of range"), std::string::npos) << log;
  EXPECT_TRUE(daemon_->running());
}
#endif

#ifndef AFSD_DAEMON_HIL
// READY=1 with its STATUS=, WATCHDOG=1 and STOPPING=1 on the fixture's notify socket, as systemd
// would see them.
TEST_F(Daemon, NotifiesReadyAndPetsTheWatchdog) {
  start({"WATCHDOG_USEC=200000"});  // start() has waited for READY=1
  EXPECT_NE(ready_status_.find("idle, powder A gap 3.00 mm"), std::string::npos) << ready_status_;
  int pets = 0;
  const auto fifth_pet = [&](const std::string& m) { return m == "WATCHDOG=1" && ++pets == 5; };
  EXPECT_TRUE(wait_for_notification(0, fifth_pet, 30.0))
      << "fewer than 5 WATCHDOG=1 (every 100 ms while the loop beats)";
  daemon_->signal(SIGTERM);
  EXPECT_TRUE(wait_for_notification(
      0, [](const std::string& m) { return m == "STOPPING=1"; }, 30.0));
  EXPECT_EQ(daemon_->wait(), 0);
  int ready = 0;
  int stopping = 0;
  for (const auto& m : notifications()) {
    ready += m.rfind("READY=1\nSTATUS=", 0) == 0;
    stopping += m == "STOPPING=1";
  }
  EXPECT_EQ(ready, 1);
  EXPECT_EQ(stopping, 1);
}

// The loop locks the daemon's memory (mlockall(MCL_FUTURE)), which makes every thread's whole stack
// resident from its start: at glibc's default of 8 MiB (RLIMIT_STACK) the stacks alone would hold
// more than the whole daemon does with rt::kThreadStackBytes (159 MiB against 73 MiB here, dem off).
TEST_F(Daemon, LockedMemoryHoldsNoFullSizeThreadStacks) {
  start();
  const std::string status = read_text(fs::path("/proc") / std::to_string(daemon_->pid()) / "status");
  // A field's number: kiB for the Vm* fields, a count for Threads.
  const auto number = [&](const std::string& field) {
    const auto at = status.find(field + ":");
    return at == std::string::npos ? -1L : std::stol(status.substr(at + field.size() + 1));
  };
  if (number("VmLck") <= 0) GTEST_SKIP() << "the daemon could not lock its memory here (no CAP_IPC_LOCK)";
  const long threads = number("Threads");
  const long default_stack_kib = 8L * 1024;
  ASSERT_GT(threads, 4) << status;
  EXPECT_LT(number("VmRSS"), threads * default_stack_kib) << status;
}

#endif

#ifdef AFSD_DAEMON_HIL
using afsd::test::inject_error_frame;

// What each drive did by itself once the daemon's heartbeat stopped at `from_s`.
struct SelfStop {
  SimEvent lost, standstill, disabled;
  double silent_ms;  // as the drive measured it
};

// The drive's consumer looks once per step and its ramp integrates each step's measured length, so
// the bounds are exact however long a stalled guest made the steps: the heartbeat is found within
// the timeout plus the step that found it, and the quick stop reaches standstill within
// speed / deceleration plus the step that reached it. 0.01 ms for the printed digits.
void expect_self_stop_within_bounds(const SelfStop& stop, double consumer_timeout_ms, const char* drive) {
  constexpr double kPrintedMs = 0.01;
  const double found_step_ms = stop.lost.number_after("step ");
  const double rpm = stop.lost.number_after(" at ");
  const double deceleration_rpm_s = stop.lost.number_after("quick stop ");
  const double standstill_step_ms = stop.standstill.number_after("step ");
  ASSERT_FALSE(std::isnan(found_step_ms) || std::isnan(rpm) || std::isnan(deceleration_rpm_s) ||
               std::isnan(standstill_step_ms))
      << stop.lost.text << " / " << stop.standstill.text;
  EXPECT_GE(stop.silent_ms, consumer_timeout_ms) << drive;
  EXPECT_LE(stop.silent_ms, consumer_timeout_ms + found_step_ms + kPrintedMs) << drive << ": " << stop.lost.text;
  const double ramp_ms = 1e3 * (stop.standstill.t_s - stop.lost.t_s);
  EXPECT_LE(ramp_ms, 1e3 * std::abs(rpm) / deceleration_rpm_s + standstill_step_ms + kPrintedMs)
      << drive << ": " << stop.lost.text << ", then " << stop.standstill.text;
}

class DaemonGone : public Daemon {
 protected:
  void run_at_speed() {
    start();
    start_monitor();
    ok({"enable"});
    ok({"set", "--omega-rpm", "50", "--u-mm-s", "10"});
    ASSERT_TRUE(wait_for_sample(
        "setpoint",
        [](const json& s) {
          return omega_measured_near(50.0)(s) && std::abs(s["u_measured_mm_s"].get<double>() - 10.0) < 0.05;
        },
        20.0))
        << "the drives never reached 50 rpm and 10 mm/s";
  }

  // Waits (up to `timeout_s`, only to bound a hang) until both drives stand disabled after losing
  // the daemon's heartbeat, and returns what they logged.
  std::optional<std::pair<SelfStop, SelfStop>> wait_for_self_stop(double from_s, double timeout_s) {
    const double until = monotonic_s() + timeout_s;
    while (monotonic_s() < until) {
      const auto events = sim_events(dir_ / "sim.err");
      auto stop_of = [&](const std::string& drive) -> std::optional<SelfStop> {
        const auto lost = first_event(events, from_s, drive + ": lost the master's heartbeat");
        if (!lost) return std::nullopt;
        const auto standstill = first_event(events, lost->t_s, drive + ": standstill");
        const auto disabled = first_event(events, lost->t_s, drive + ": CiA 402 switch on disabled");
        if (!standstill || !disabled) return std::nullopt;
        const auto at = lost->text.find("silent ");
        return SelfStop{*lost, *standstill, *disabled, std::stod(lost->text.substr(at + 7))};
      };
      const auto screw = stop_of("screw");
      const auto traverse = stop_of("traverse");
      if (screw && traverse) return std::pair{*screw, *traverse};
      sleep_s(0.2);
    }
    std::cerr << read_text(dir_ / "sim.err");
    return std::nullopt;
  }

  void expect_self_stop(const SelfStop& screw, const SelfStop& traverse, double gone_s, const char* how) {
    // Each drive's consumer waited its own timeout (canopen.*_consumer_timeout_ms of the HIL config),
    // and no longer than the step that found it; each ramp took no longer than its deceleration.
    expect_self_stop_within_bounds(screw, 1000.0, "screw");
    expect_self_stop_within_bounds(traverse, 1200.0, "traverse");
    EXPECT_LE(screw.standstill.t_s, traverse.standstill.t_s) << "the traverse stopped before the screw";
    EXPECT_TRUE(read_text(dir_ / "sim.err").find("screw: error code 0x8130") != std::string::npos);
    std::printf(
        "daemon %s: screw at standstill %.3f s later (consumer fired after %.1f ms of silence, ramp %.1f ms), "
        "traverse %.3f s later (%.1f ms, ramp %.1f ms)\n",
        how, screw.standstill.t_s - gone_s, screw.silent_ms, 1e3 * (screw.standstill.t_s - screw.lost.t_s),
        traverse.standstill.t_s - gone_s, traverse.silent_ms, 1e3 * (traverse.standstill.t_s - traverse.lost.t_s));
  }

  // Neither drive turned again since `from_s`.
  void expect_nothing_moved_since(double from_s) {
    const auto events = sim_events(dir_ / "sim.err");
    EXPECT_FALSE(first_event(events, from_s, "screw: turning")) << read_text(dir_ / "sim.err");
    EXPECT_FALSE(first_event(events, from_s, "traverse: turning")) << read_text(dir_ / "sim.err");
  }
};

TEST_F(DaemonGone, KilledDaemonTheDrivesStopByThemselvesAndARestartMovesNothingUntilEnabled) {
  run_at_speed();
  const double killed_s = monotonic_s();
  daemon_->signal(SIGKILL);
  daemon_->wait();
  const auto stops = wait_for_self_stop(killed_s, 30.0);
  ASSERT_TRUE(stops) << "the drives did not stop by themselves";
  expect_self_stop(stops->first, stops->second, killed_s, "SIGKILL");

  const double restarted_s = monotonic_s();
  const std::size_t before_restart = monitor_samples().size();
  start_daemon();
  // Two seconds of the new daemon's cycles (100 Hz in the guest), then the drives are still.
  ASSERT_TRUE(wait_for_sample(
      "setpoint", [](const json& s) { return s["cycle"].get<int>() >= 200; }, 30.0));
  const auto& samples = monitor_samples();
  for (auto s = samples.begin() + static_cast<std::ptrdiff_t>(before_restart); s != samples.end(); ++s) {
    if ((*s)["topic"] != "setpoint") continue;
    EXPECT_EQ((*s)["omega_measured_rpm"].get<double>(), 0.0) << s->dump();
    EXPECT_EQ((*s)["u_measured_mm_s"].get<double>(), 0.0) << s->dump();
  }
  expect_nothing_moved_since(restarted_s);
  // The drives told the new daemon why they had stopped.
  EXPECT_NE(read_text(dir_ / "daemon.err").find("error code 0x8130"), std::string::npos)
      << read_text(dir_ / "daemon.err");
  ok({"enable"});
  ok({"set", "--omega-rpm", "30", "--u-mm-s", "10"});
  EXPECT_TRUE(wait_for_sample("setpoint", omega_measured_near(30.0, 0.5), 20.0)) << "the screw never ran again";
}

TEST_F(DaemonGone, HungDaemonTheDrivesStopByThemselvesAndStayStoppedWhenItResumes) {
  run_at_speed();
  const double hung_s = monotonic_s();
  daemon_->signal(SIGSTOP);
  const auto stops = wait_for_self_stop(hung_s, 30.0);
  // The resumed daemon may publish what follows before the checks below get to wait for it.
  const std::size_t before_resume = monitor_samples().size();
  const double resumed_s = monotonic_s();
  daemon_->signal(SIGCONT);
  ASSERT_TRUE(stops) << "the drives did not stop by themselves";
  expect_self_stop(stops->first, stops->second, hung_s, "SIGSTOP");
  // The resumed daemon finds the drives out of NMT operational and safe-stops instead of driving on.
  EXPECT_TRUE(wait_for_sample_from(
      before_resume, "alarm",
      [](const json& a) {
        return a["code"].get<std::uint32_t>() == alarm_code::kDriveNotOperational && a["active"].get<bool>();
      },
      20.0))
      << "the daemon did not notice the drives left operational";
  EXPECT_TRUE(wait_for_sample_from(
      before_resume, "setpoint",
      [](const json& s) { return s["clamp_reason"] == "fault" && !s["enabled"].get<bool>(); }, 20.0))
      << "no safe stop";
  expect_nothing_moved_since(resumed_s);
  // The operator's enable boots them again, and they run.
  enable_once_the_fault_is_gone(30.0);
  ok({"set", "--omega-rpm", "30", "--u-mm-s", "10"});
  EXPECT_TRUE(wait_for_sample("setpoint", omega_measured_near(30.0, 0.5), 30.0)) << "the screw never ran again";
}

// Junk on the bus, in the manner of `cangen vcan0 -g 0.5 -I r -L r -D r -n 8000` but seeded, so every
// run replays the same burst (written as a candump log and replayed with canplayer): 8000 frames
// 0.5 ms apart, random lengths 0..8 and data, random standard IDs, every fourth on one of the
// drives' TPDO or EMCY COB-IDs (so the burst tests the rules, not luck). Left out: what no master
// can tell from a real frame (docs/architecture.md section 6.2) - NMT commands, SDO requests and
// RPDOs of the right length to the drives (they would act on them), well-formed heartbeats, and
// EMCYs that are well-formed and of a code the drive sends.
struct JunkBurst {
  std::string log;                       // candump log format: "(sec.usec) vcan0 ID#DATA"
  std::uint64_t length_errors = 0;       // on a TPDO COB-ID with another length than its mapping
  std::uint64_t right_length_tpdos = 0;  // decoded: each is at most one implausible sample
  std::uint64_t emcys = 0;               // on an EMCY COB-ID: every one is junk
  std::uint64_t frames = 0;
};

JunkBurst junk_burst(std::uint32_t seed, int count, double gap_s) {
  constexpr std::uint32_t kAimed[] = {0x181, 0x182, 0x281, 0x282, 0x081, 0x082};
  std::mt19937 random(seed);
  auto uniform = [&random](std::uint32_t below) { return static_cast<std::uint32_t>(random() % below); };
  JunkBurst burst;
  std::ostringstream log;
  double t_s = 1.0;
  for (int i = 0; burst.frames < static_cast<std::uint64_t>(count); ++i) {
    const std::uint32_t id = i % 4 == 0 ? kAimed[uniform(6)] : uniform(0x800);
    const std::uint32_t len = uniform(9);
    std::array<std::uint8_t, 8> data{};
    for (std::uint32_t b = 0; b < len; ++b) data[b] = static_cast<std::uint8_t>(uniform(256));
    const std::uint32_t node = id & 0x7F;
    const std::uint32_t function = id & 0x780;
    const bool drive = node == 1 || node == 2;
    const std::uint8_t state = data[0] & 0x7F;
    const bool heartbeat = function == 0x700 && len == 1 && (state == 0 || state == 4 || state == 5 || state == 0x7F);
    const afsd::canopen::Emcy emcy{static_cast<std::uint16_t>(data[0] | data[1] << 8), data[2], {}};
    const bool real_looking_emcy = function == 0x080 && drive && len == 8 && afsd::canopen::emcy_well_formed(emcy) &&
                                   afsd::asda_a2::sends_emcy_code(emcy.code);
    if (id == 0x000 || (drive && (function == 0x600 || (function == 0x200 && len == 6))) || heartbeat ||
        real_looking_emcy) {
      continue;
    }
    ++burst.frames;
    if (drive && (function == 0x180 || function == 0x280)) {
      const std::uint32_t mapped = function == 0x180 ? 6 : 5;
      ++(len == mapped ? burst.right_length_tpdos : burst.length_errors);
    }
    if (drive && function == 0x080) ++burst.emcys;
    char line[80];
    std::snprintf(line, sizeof line, "(%.6f) vcan0 %03X#", t_s, id);
    log << line;
    for (std::uint32_t b = 0; b < len; ++b) {
      std::snprintf(line, sizeof line, "%02X", data[b]);
      log << line;
    }
    log << "\n";
    t_s += gap_s;
  }
  burst.log = log.str();
  return burst;
}

std::uint64_t junk_total(const json& health) {
  return health["pdo_length_errors"].get<std::uint64_t>() + health["implausible_samples"].get<std::uint64_t>() +
         health["emcy_junk"].get<std::uint64_t>();
}

TEST_F(Daemon, JunkBurstIsCountedAndChangesNothing) {
  const JunkBurst burst = junk_burst(14, 8000, 0.0005);
  std::ofstream(dir_ / "junk.log") << burst.log;
  std::printf(
      "junk burst: %llu frames, %llu on the drives' TPDO COB-IDs with another length, %llu with the "
      "mapped length, %llu on their EMCY COB-IDs\n",
      static_cast<unsigned long long>(burst.frames), static_cast<unsigned long long>(burst.length_errors),
      static_cast<unsigned long long>(burst.right_length_tpdos), static_cast<unsigned long long>(burst.emcys));
  start();
  start_monitor();
  // As an operator would on a loaded host: a guest stall that lets the heartbeats lapse before the
  // burst safe-stops the daemon; enable again once the fault is gone, and set again.
  bool at_speed = false;
  for (int attempt = 0; attempt < 3 && !at_speed; ++attempt) {
    enable_once_the_fault_is_gone(30.0);
    ok({"set", "--omega-rpm", "50", "--u-mm-s", "10"});
    at_speed = wait_for_sample(
        "setpoint",
        [](const json& s) {
          return s["omega_cmd_rpm"].get<double>() == 50.0 && omega_measured_near(50.0)(s) &&
                 std::abs(s["u_measured_mm_s"].get<double>() - 10.0) < 0.05;
        },
        30.0);
  }
  ASSERT_TRUE(at_speed) << "the drives never reached 50 rpm and 10 mm/s";
  ASSERT_TRUE(wait_for_sample(
      "prediction", [](const json&) { return true; }, 10.0));
  ASSERT_TRUE(wait_for_sample(
      "loop_health", [](const json& h) { return junk_total(h) == 0; }, 10.0))
      << "junk before the burst";
  const std::size_t burst_from = monitor_samples().size();
  const json before = of_topic(monitor_samples(), "prediction").back();
  const std::string clamp_before = of_topic(monitor_samples(), "setpoint").back()["clamp_reason"];

  const auto replay_start = std::chrono::steady_clock::now();
  const auto replay = run_process({"/usr/bin/canplayer", "-I", (dir_ / "junk.log").string()});
  const double replay_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - replay_start).count();
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  // The burst is over for the daemon once its junk warning is cleared (5 s without junk): every
  // frame that reached it has been counted. Then one more health and prediction sample.
  ASSERT_TRUE(wait_for_sample_from(
      burst_from, "alarm",
      [](const json& a) { return a["code"].get<std::uint32_t>() == alarm_code::kBusJunk && !a["active"].get<bool>(); },
      60.0))
      << "the junk warning was never cleared";
  ASSERT_TRUE(wait_for_sample(
      "loop_health", [](const json&) { return true; }, 10.0));
  ASSERT_TRUE(wait_for_sample(
      "prediction", [](const json&) { return true; }, 10.0));
  const auto& samples = monitor_samples();
  const std::vector<json> during(samples.begin() + static_cast<std::ptrdiff_t>(burst_from), samples.end());
  const json after = of_topic(during, "prediction").back();
  const json health = of_topic(during, "loop_health").back();
  std::printf(
      "counted: %llu PDOs of another length, %llu implausible samples, %llu EMCYs (burst replayed in %.2f s, "
      "%zu setpoint samples watched)\n",
      static_cast<unsigned long long>(health["pdo_length_errors"].get<std::uint64_t>()),
      static_cast<unsigned long long>(health["implausible_samples"].get<std::uint64_t>()),
      static_cast<unsigned long long>(health["emcy_junk"].get<std::uint64_t>()), replay_s,
      of_topic(during, "setpoint").size());

  EXPECT_TRUE(daemon_->running());
  // Counted, and nothing real counted as junk. A guest stalled long enough for its socket buffer
  // to overflow may see fewer frames than were sent, hence at most, not equal.
  EXPECT_GT(health["pdo_length_errors"].get<std::uint64_t>(), 0u);
  EXPECT_LE(health["pdo_length_errors"].get<std::uint64_t>(), burst.length_errors);
  EXPECT_GT(health["implausible_samples"].get<std::uint64_t>(), 0u);
  EXPECT_LE(health["implausible_samples"].get<std::uint64_t>(), burst.right_length_tpdos);
  EXPECT_GT(health["emcy_junk"].get<std::uint64_t>(), 0u);
  EXPECT_LE(health["emcy_junk"].get<std::uint64_t>(), burst.emcys);
  // Reported once as a warning; no jam, no safe stop, no drive alarm.
  int warnings = 0;
  for (const auto& a : of_topic(during, "alarm")) {
    const auto code = a["code"].get<std::uint32_t>();
    if (code == alarm_code::kBusJunk && a["active"].get<bool>()) {
      ++warnings;
      EXPECT_EQ(a["severity"], "warning") << a.dump();
      continue;
    }
    EXPECT_FALSE(a["active"].get<bool>() && code != alarm_code::kBusJunk) << "alarm during the burst: " << a.dump();
  }
  EXPECT_EQ(warnings, 1);
  // The daemon in control throughout: the same commands, the screw feeding, no clearing manoeuvre.
  for (const auto& s : of_topic(during, "setpoint")) {
    ASSERT_EQ(s["omega_cmd_rpm"].get<double>(), 50.0) << s.dump();
    ASSERT_EQ(s["u_cmd_mm_s"].get<double>(), 10.0) << s.dump();
    ASSERT_TRUE(s["enabled"].get<bool>()) << s.dump();
    ASSERT_EQ(s["clamp_reason"], clamp_before) << s.dump();
    ASSERT_LT(std::abs(s["omega_measured_rpm"].get<double>() - 50.0), 1.0) << s.dump();
    ASSERT_LT(std::abs(s["u_measured_mm_s"].get<double>() - 10.0), 0.05) << s.dump();
  }
  // The totals grew at the model's rate for 50 rpm and 10 mm/s, nothing more.
  const double elapsed_s =
      static_cast<double>(after["time_unix_ns"].get<std::uint64_t>() - before["time_unix_ns"].get<std::uint64_t>()) /
      1e9;
  const double expected_g = before["mfr_g_s"].get<double>() * elapsed_s;
  const double deposited_g = after["deposited_g"].get<double>() - before["deposited_g"].get<double>();
  const double travel_mm = after["travel_mm"].get<double>() - before["travel_mm"].get<double>();
  std::printf("over %.2f s: deposited %.4f g (model: %.4f g), travel %.1f mm (10 mm/s: %.1f mm)\n", elapsed_s,
              deposited_g, expected_g, travel_mm, 10.0 * elapsed_s);
  // The stamps are taken when the samples are queued; the bridge's decimation shifts them by up
  // to a telemetry period (20 ms of 50 Hz) each.
  EXPECT_NEAR(deposited_g, expected_g, 0.02 * expected_g + before["mfr_g_s"].get<double>() * 0.04);
  EXPECT_NEAR(travel_mm, 10.0 * elapsed_s, 0.02 * 10.0 * elapsed_s + 0.4);
}

TEST_F(Daemon, BusOffSafeStopsAndTheOperatorRestartsAfterRecovery) {
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "40", "--u-mm-s", "10"});
  ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(40.0), 20.0)) << "the screw never reached 40 rpm";
  inject_error_frame(CAN_ERR_BUSOFF);
  EXPECT_TRUE(wait_for_sample(
      "setpoint", [](const json& s) { return s["clamp_reason"] == "fault"; }, 10.0))
      << "no safe stop";
  sleep_s(1.0);
  inject_error_frame(CAN_ERR_RESTARTED);  // what the kernel says after restart-ms / ip link restart
  sleep_s(2.0);
  enable_once_the_fault_is_gone(30.0);  // the cause is gone: the drives restart
  ok({"set", "--omega-rpm", "30"});
  EXPECT_TRUE(wait_for_sample(
      "setpoint", [](const json& s) { return s["enabled"].get<bool>() && omega_measured_near(30.0, 0.5)(s); }, 20.0))
      << "the screw never ran at 30 rpm again";
  const auto samples = samples_after(1.0);
  bool bus_off_alarm = false;
  for (const auto& a : of_topic(samples, "alarm")) {
    const std::string message = a["message"];
    bus_off_alarm |= a["code"].get<std::uint32_t>() == alarm_code::kBusState && a["severity"] == "critical" &&
                     message.find("-> bus-off") != std::string::npos;
  }
  EXPECT_TRUE(bus_off_alarm);
  bool safe_stopped = false;
  for (const auto& s : of_topic(samples, "setpoint")) safe_stopped |= s["clamp_reason"] == "fault";
  EXPECT_TRUE(safe_stopped);
  const auto last = of_topic(samples, "setpoint").back();
  EXPECT_TRUE(last["enabled"].get<bool>());
  EXPECT_NEAR(last["omega_measured_rpm"].get<double>(), 30.0, 0.5);
}
#endif

}  // namespace
