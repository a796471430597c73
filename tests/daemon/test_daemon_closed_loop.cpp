// afsd-feederd as a real process, steered with afsd-cmd and observed with afsd-monitor --json over
// real DDS: the closed-loop scenarios of issue 4. Built twice:
//   test_daemon_closed_loop (integration): can.interface sim, the drives simulated in-process;
//   test_daemon_hil (hil, AFSD_DAEMON_HIL): inside User-Mode Linux on real vcan0, the drives in a
//   separate afsd-sim-drive process, plus a bus-off.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include "daemon/alarm_codes.hpp"
#include "models/feeder/feeder_model.hpp"
#include "tests/support/daemon_fixture.hpp"

namespace {

using namespace afsd::test;
namespace fs = std::filesystem;
using nlohmann::json;
namespace alarm_code = afsd::daemon::alarm_code;

const afsd::feeder::FeederModel kModelA({}, {2700.0, 0.91, 5.0}, {0.55, 0.243, 0.3});

// A setpoint sample whose measured screw speed is within `tolerance_rpm` of `omega_rpm`.
auto omega_measured_near(double omega_rpm, double tolerance_rpm = 1.0) {
  return [=](const json& s) { return std::abs(s["omega_measured_rpm"].get<double>() - omega_rpm) < tolerance_rpm; };
}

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
  const auto last = setpoints.back();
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
  const auto setpoints = of_topic(samples_after(5.0), "setpoint");
  ASSERT_FALSE(setpoints.empty());
  const auto last = setpoints.back();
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
  replace("  resume_factor: 0.7", "  resume_factor: 0.5");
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

TEST_F(Daemon, LostHeartbeatSafeStopsWithinTheTimeoutPlusOnePeriod) {
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "40", "--u-mm-s", "10"});
  ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(40.0), 20.0)) << "the screw never reached 40 rpm";
  sim("heartbeat 2 off");
  EXPECT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) {
        return s["clamp_reason"] == "fault" && s["omega_cmd_rpm"].get<double>() == 0.0 && !s["enabled"].get<bool>();
      },
      10.0))
      << "no safe stop";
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
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "40", "--u-mm-s", "10"});
  ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(40.0), 20.0)) << "the screw never reached 40 rpm";
  sim("alarm 2 0x2310");
  ASSERT_TRUE(wait_for_sample(
      "setpoint", [](const json& s) { return s["clamp_reason"] == "fault" && !s["enabled"].get<bool>(); }, 20.0))
      << "no safe stop";
  ok({"enable"});
  // The traverse that tripped runs again. (The screw may have to clear a jam first: the traverse
  // stopped at once while the screw ran down, so the simulated powder packs the gap.)
  EXPECT_TRUE(wait_for_sample(
      "setpoint",
      [](const json& s) {
        return s["enabled"].get<bool>() && std::abs(s["u_measured_mm_s"].get<double>() - 10.0) < 0.5;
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
  const auto samples = samples_after(1.5);
  int rejections = 0;
  for (const auto& a : of_topic(samples, "alarm")) {
    if (a["code"].get<std::uint32_t>() == alarm_code::kCommandRejected) ++rejections;
  }
  EXPECT_EQ(rejections, 3);
  const auto last = of_topic(samples, "setpoint").back();
  EXPECT_DOUBLE_EQ(last["omega_asked_rpm"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(last["gap_mm"].get<double>(), 3.0);
}

#endif

TEST_F(Daemon, SigtermStopsScrewFirstThenTraverseThenDisablesTheDrives) {
  // Slow drives, so the sequence spans many telemetry samples.
  replace("  acceleration_limit_rpm_s: 6000.0", "  acceleration_limit_rpm_s: 300.0");
  start();
  start_monitor();
  ok({"enable"});
  ok({"set", "--omega-rpm", "60", "--u-mm-s", "20"});
  ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(60.0), 20.0)) << "the screw never reached 60 rpm";
  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait(), 0);
  const auto samples = samples_after(1.0);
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
  replace("  jam_margin_fraction: 0.2 ", "  jam_margin_fraction: 0.3 ");
  std::ofstream(config()) << config_text_;
  daemon_->signal(SIGHUP);
  sleep_s(1.5);
  replace("  jam_margin_fraction: 0.3 ", "  jam_margin_fraction: 3.0 ");
  std::ofstream(config()) << config_text_;
  daemon_->signal(SIGHUP);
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
// READY=1 and WATCHDOG=1 on a notify socket of the test's, as systemd would see them.
TEST_F(Daemon, NotifiesReadyAndPetsTheWatchdog) {
  const std::string path = (dir_ / "notify.sock").string();
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  path.copy(addr.sun_path, sizeof(addr.sun_path) - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  timeval timeout{0, 100000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  std::vector<std::string> messages;
  std::atomic<bool> collecting{true};
  std::thread collector([&] {
    char buffer[4096];
    while (collecting) {
      const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
      if (n > 0) messages.emplace_back(buffer, static_cast<std::size_t>(n));
    }
  });
  start({"NOTIFY_SOCKET=" + path, "WATCHDOG_USEC=200000"});
  sleep_s(1.5);
  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait(), 0);
  daemon_.reset();
  collecting = false;
  collector.join();
  ::close(fd);
  int ready = 0;
  int watchdog = 0;
  int stopping = 0;
  for (const auto& m : messages) {
    ready += m.rfind("READY=1\nSTATUS=", 0) == 0;
    watchdog += m == "WATCHDOG=1";
    stopping += m == "STOPPING=1";
  }
  EXPECT_EQ(ready, 1);
  EXPECT_GE(watchdog, 5);  // every 100 ms while the loop beats
  EXPECT_EQ(stopping, 1);
}

#endif

#ifdef AFSD_DAEMON_HIL
using afsd::test::inject_error_frame;

// One line of afsd-sim-drive's event log: "[T] screw: standstill", T in CLOCK_MONOTONIC seconds.
struct SimEvent {
  double t_s;
  std::string text;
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

// What each drive did by itself once the daemon's heartbeat stopped at `from_s`.
struct SelfStop {
  SimEvent lost, standstill, disabled;
  double silent_ms;  // as the drive measured it
};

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
    // Each drive's consumer waited its own timeout (canopen.*_consumer_timeout_ms of the HIL config).
    EXPECT_GE(screw.silent_ms, 1000.0);
    EXPECT_GE(traverse.silent_ms, 1200.0);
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
