// The daemon's DEM twin end to end: afsd-feederd as a process with the reduced feeder DEM case
// (tests/support/dem_config.hpp; the bed settled once by the dem_settled_bed fixture), observed over
// real DDS with afsd-monitor --json. dem.mode thread: results on afsd/dem_result, the loop's
// deadlines kept while the DEM thread settles a bed of its own and runs a point, a calibration
// reaching the loop as a new model version, a DEM failure leaving the daemon on the model, SIGTERM
// cancelling a run; dem.mode remote: two `afsd-dem worker` processes, one killed mid-run.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>

#include "daemon/alarm_codes.hpp"
#include "models/feeder/feeder_model.hpp"
#include "tests/support/daemon_fixture.hpp"
#include "tests/support/deadline_skip.hpp"
#include "tests/support/powders.hpp"
#include "tests/support/stall_probe.hpp"

namespace {

using namespace afsd::test;
namespace fs = std::filesystem;
using nlohmann::json;

using afsd::daemon::alarm_code::kDemCalibrated;
using afsd::daemon::alarm_code::kDemFailed;
using afsd::daemon::alarm_code::kDemPowderRefused;
using afsd::daemon::alarm_code::kDemWorkerLost;

// Generous: a DEM point of the reduced case takes seconds, more when other builds share the cores.
constexpr double kDemWaitS = 300.0;

class DemDaemon : public Daemon {
 protected:
  void SetUp() override {
    Daemon::SetUp();
    set("dem", reduced_dem_section("thread", dem_test_cache_dir()));
  }

  static std::vector<json> alarms_with_code(const std::vector<json>& samples, std::uint32_t code) {
    std::vector<json> out;
    for (const auto& a : of_topic(samples, "alarm")) {
      if (a["code"].get<std::uint32_t>() == code) out.push_back(a);
    }
    return out;
  }

  void feed_at(const std::string& omega_rpm, const std::string& u_mm_s) {
    ok({"enable"});
    ok({"set", "--omega-rpm", omega_rpm, "--u-mm-s", u_mm_s});
  }

  // Feeds, waits until the DEM thread has begun its first point (the daemon's STATUS= says so), lets it work a second
  // and sends SIGTERM; returns the seconds to the daemon's exit (expected: 0, in sequence).
  double sigterm_once_the_dem_runs() {
    feed_at("100", "20");
    EXPECT_TRUE(wait_for_notification(
        0, [](const std::string& m) { return m.find("; DEM running, 1 points begun") != std::string::npos; }, 30.0))
        << read_text(dir_ / "daemon.err");
    sleep_s(1.0);
    const auto t0 = std::chrono::steady_clock::now();
    daemon_->signal(SIGTERM);
    EXPECT_EQ(daemon_->wait(), 0);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  // The loop between two instants, from loop_health's cumulative counts: the last sample at or before
  // `begin_ns` (else the first) and the first at or after `end_ns` (else the last).
  static LoopWindow loop_between(const std::vector<json>& samples, double begin_ns, double end_ns) {
    const auto health = of_topic(samples, "loop_health");
    if (health.empty()) return {};
    json before = health.front(), after = health.back();
    for (const auto& h : health) {
      EXPECT_DOUBLE_EQ(h["period_us"].get<double>(), 2000.0);  // 500 Hz
      if (h["time_unix_ns"].get<double>() <= begin_ns) before = h;
    }
    for (auto h = health.rbegin(); h != health.rend(); ++h) {
      if ((*h)["time_unix_ns"].get<double>() >= end_ns) after = *h;
    }
    return {after["cycles"].get<std::uint64_t>() - before["cycles"].get<std::uint64_t>(),
            after["overruns"].get<std::uint64_t>() - before["overruns"].get<std::uint64_t>()};
  }
  // The window in which a DEM result's point ran: its publish time less its wall time, to publish.
  static LoopWindow loop_while_dem_ran(const std::vector<json>& samples, const json& result) {
    const double end_ns = result["time_unix_ns"].get<double>();
    const LoopWindow w = loop_between(samples, end_ns - result["wall_s"].get<double>() * 1e9, end_ns);
    std::cout << "loop while DEM case " << result["case_id"] << " ran " << result["wall_s"] << " s: " << w.cycles
              << " cycles at 500 Hz, " << w.overruns << " overruns\n";
    return w;
  }
  // Seconds of CPU time the hypervisor took from this VM, all CPUs together (/proc/stat "steal"):
  // printed beside the overruns, since on a shared host the loop misses deadlines whenever its vCPU
  // is taken away, whatever runs inside.
  static double stolen_s() {
    std::ifstream in("/proc/stat");
    std::string cpu;
    double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
    in >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal;
    return steal / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }
  static double unix_now_ns() {
    return std::chrono::duration<double, std::nano>(std::chrono::system_clock::now().time_since_epoch()).count();
  }
};

TEST_F(DemDaemon, ResultsArriveOnDdsWhileTheLoopKeepsEveryDeadline) {
  // No settled bed yet: the DEM thread pours and settles the bed (its allocation-heavy part), then
  // runs the point; the loop must keep its deadlines through both.
  const fs::path cache = dir_ / "empty-cache";
  set("dem.cache_dir", cache.string());
  // The loop runs SCHED_FIFO at the config's rt_priority (80) as root: the probes one above it,
  // four wakes per 2 ms period, a wake 0.5 ms late noted (bench/soak.sh's period and threshold).
  StallProbes probes(81, 0.5e-3, 0.5e-3);
  start();
  start_monitor();
  const double busy_begin_ns = unix_now_ns();
  const double steal_busy_begin_s = stolen_s();
  feed_at("100", "20");
  ASSERT_TRUE(wait_for([](const std::vector<json>& s) { return !of_topic(s, "dem_result").empty(); }, kDemWaitS))
      << read_text(dir_ / "daemon.err");
  const double steal_busy_s = stolen_s() - steal_busy_begin_s;
  // Then as long again with the DEM idle (the point stays, nothing reruns): the machine's own record.
  const double busy_s = (unix_now_ns() - busy_begin_ns) / 1e9;
  const double idle_s = std::max(busy_s, 10.0);
  const double steal_idle_begin_s = stolen_s();
  const auto samples = samples_after(idle_s + 1.0);
  const double steal_idle_s = stolen_s() - steal_idle_begin_s;
  probes.stop();

  const json r = of_topic(samples, "dem_result").front();
  EXPECT_EQ(r["case_id"].get<int>(), 1);
  EXPECT_EQ(r["request_id"].get<int>(), 0);
  EXPECT_EQ(r["worker_name"], "afsd-feederd");
  EXPECT_EQ(r["powder_name"], "A");
  EXPECT_NEAR(r["u_mm_s"].get<double>(), 20.0, 1.0);
  EXPECT_NEAR(r["omega_rpm"].get<double>(), 100.0, 5.0);
  EXPECT_DOUBLE_EQ(r["gap_mm"].get<double>(), 3.0);
  EXPECT_GE(r["mfr_g_s"].get<double>(), 0.0);
  EXPECT_GT(r["phi_cell1_mean"].get<double>(), 0.0);
  EXPECT_LT(r["phi_cell1_max"].get<double>(), 0.75);
  EXPECT_GT(r["particles"].get<int>(), 100);
  EXPECT_GT(r["steps"].get<int>(), 0);
  EXPECT_GT(r["wall_s"].get<double>(), 0.0);
  std::cout << "DEM result: " << r.dump() << "\n";

  const std::string log = read_text(dir_ / "daemon.err");
  const auto at = log.find("dem: thread started at ");
  ASSERT_NE(at, std::string::npos) << log;
  std::cout << log.substr(at, log.find('\n', at) - at) << "\n";
  const auto settled_at = log.find("dem: bed settled in ");
  ASSERT_NE(settled_at, std::string::npos) << "the window was to cover a settle: " << log;
  std::cout << log.substr(settled_at, log.find('\n', settled_at) - settled_at) << "\n";

  // The loop's deadlines from the feed command to the result (settle, then point), and after; when
  // the busy window's misses count against the DEM: tests/support/deadline_skip.hpp.
  const double result_ns = r["time_unix_ns"].get<double>();
  const LoopWindow busy = loop_between(samples, busy_begin_ns, result_ns);
  const LoopWindow idle = loop_between(samples, result_ns, result_ns + idle_s * 1e9);
  const double lost_busy_s = probes.lost_s(busy_begin_ns, result_ns);
  const double lost_idle_s = probes.lost_s(result_ns, result_ns + idle_s * 1e9);
  std::cout << "loop while the DEM settled and ran (" << busy_s << " s): " << busy.cycles << " cycles at 500 Hz, "
            << busy.overruns << " overruns; host stole " << steal_busy_s << " s of CPU, the probes lost "
            << lost_busy_s * 1e3 << " ms\n"
            << "loop with the DEM idle afterwards: " << idle.cycles << " cycles, " << idle.overruns
            << " overruns; host stole " << steal_idle_s << " s of CPU, the probes lost " << lost_idle_s * 1e3 << " ms\n"
            << (probes.running() ? "" : "no stall probes (SCHED_FIFO not permitted): steal alone judges\n");
  EXPECT_GT(busy.cycles, 0u);
  constexpr double kPeriodS = 2e-3;
  const std::string skip = deadline_skip_reason(busy, idle, steal_busy_s + lost_busy_s, kPeriodS);
  if (!skip.empty()) GTEST_SKIP() << skip;
  EXPECT_EQ(busy.overruns, 0u) << "while the DEM settled and ran, with none in " << idle.cycles
                               << " idle cycles after (host steal " << steal_busy_s << " s busy, " << steal_idle_s
                               << " s idle; probes lost " << lost_busy_s * 1e3 << " ms busy)";
}

TEST_F(DemDaemon, CalibrationReachesTheLoopAsANewModelVersion) {
  // Measured points made with known coefficients: the first calibration recovers them; the DEM's
  // first result refits again and the loop's model version moves on once more.
  const afsd::feeder::MfrCoefficients truth{0.47, 0.31, 0.3};
  const afsd::feeder::FeederModel model({}, shipped_powder("A").physics, truth);
  std::ofstream csv(dir_ / "measured.csv");
  csv << "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n";
  for (const double u : {5.0, 10.0, 20.0}) {
    for (double omega = 10.0; omega <= 120.0; omega += 10.0) {
      csv << u << "," << omega << ",3," << model.mfr_g_s({u, omega, 3.0}) << ",0\n";
    }
  }
  csv.close();
  set("dem.measured_points_file", (dir_ / "measured.csv").string());
  start();
  start_monitor();
  feed_at("100", "20");
  ASSERT_TRUE(wait_for(
      [](const std::vector<json>& s) {
        const auto p = of_topic(s, "prediction");
        return !of_topic(s, "dem_result").empty() && !p.empty() && p.back()["model_version"].get<int>() >= 3;
      },
      kDemWaitS))
      << read_text(dir_ / "daemon.err");
  const auto samples = samples_after(0.5);
  const auto predictions = of_topic(samples, "prediction");

  // Version 1 is the config; 2 the measured points' calibration, in use from before the monitor came.
  const auto& first = predictions.front();
  EXPECT_EQ(first["model_version"].get<int>(), 2);
  EXPECT_NEAR(first["phi_gap"].get<double>(), truth.phi_gap, 1e-6);
  EXPECT_NEAR(first["phi_screw_eta"].get<double>(), truth.phi_screw_eta, 1e-6);
  // Where they come from: fitted, from the measured points on each branch, with their standard errors.
  EXPECT_TRUE(first["phi_gap_fitted"].get<bool>());
  EXPECT_TRUE(first["phi_screw_eta_fitted"].get<bool>());
  EXPECT_EQ(first["phi_gap_points"].get<int>() + first["phi_screw_eta_points"].get<int>(), 36);
  EXPECT_GE(first["phi_screw_eta_points"].get<int>(), 3);
  EXPECT_LT(first["phi_gap_std_error"].get<double>(), 1e-6);    // exact data
  EXPECT_TRUE(first["rf_crit_dem"].is_null()) << first.dump();  // no jammed point yet
  const auto& last = predictions.back();
  EXPECT_GE(last["model_version"].get<int>(), 3);
  EXPECT_TRUE(last["phi_gap"].get<double>() != truth.phi_gap ||
              last["phi_screw_eta"].get<double>() != truth.phi_screw_eta || last["rf_crit_dem"].is_number())
      << last.dump();
  EXPECT_GE(alarms_with_code(samples, kDemCalibrated).size(), 1u);
  std::cout << "calibrated: " << last.dump() << "\n";
  std::istringstream log(read_text(dir_ / "daemon.err"));
  for (std::string line; std::getline(log, line);) {
    if (line.find("dem: calibration") != std::string::npos) std::cout << line << "\n";
  }
  loop_while_dem_ran(samples, of_topic(samples, "dem_result").back());
}

TEST_F(DemDaemon, CalibrationFromTheFirstDemPointAloneChangesNothingAndSaysWhy) {
  // The run: the daemon on its defaults (no measured points, dem.calibration_min_points_per_branch
  // 3) feeding at U 10 mm/s, 50 rpm, gap 3 mm with powder A. The DEM's one point must not change the
  // model: version 1 stays, the coefficients stay the powder file's, RF_crit(DEM) is none, and the
  // log says why.
  start();
  start_monitor();
  feed_at("50", "10");
  const std::string logged = "dem: calibration for powder A from 1 DEM and 0 measured points: ";
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(kDemWaitS);
  while (read_text(dir_ / "daemon.err").find(logged) == std::string::npos && daemon_->running() &&
         std::chrono::steady_clock::now() < until) {
    sleep_s(0.2);
  }
  const std::string log = read_text(dir_ / "daemon.err");
  const auto at = log.find(logged);
  ASSERT_NE(at, std::string::npos) << log;
  const std::string line = log.substr(at, log.find('\n', at) - at);
  std::cout << line << "\n";
  EXPECT_NE(line.find("phi_gap 0.55 kept ("), std::string::npos) << line;
  EXPECT_NE(line.find("phi_screw_eta 0.243 kept ("), std::string::npos) << line;
  EXPECT_NE(line.find("3 needed)"), std::string::npos) << line;
  EXPECT_NE(line.find("RF_crit none (needs jammed and free points: "), std::string::npos) << line;
  EXPECT_NE(line.find("; nothing changed"), std::string::npos) << line;

  // A prediction published after the calibration: the model as the config made it.
  ASSERT_TRUE(wait_for_sample(
      "prediction", [](const json&) { return true; }, 30.0));
  const auto screen = run_process({kBin + "/afsd-monitor", "--config", config(), "--once"});
  const auto samples = samples_after(0.0);
  ASSERT_FALSE(of_topic(samples, "dem_result").empty());
  const auto p = of_topic(samples, "prediction").back();
  EXPECT_EQ(p["model_version"].get<int>(), 1) << p.dump();
  EXPECT_DOUBLE_EQ(p["phi_gap"].get<double>(), 0.55);
  EXPECT_DOUBLE_EQ(p["phi_screw_eta"].get<double>(), 0.243);
  EXPECT_FALSE(p["phi_gap_fitted"].get<bool>());
  EXPECT_FALSE(p["phi_screw_eta_fitted"].get<bool>());
  EXPECT_EQ(p["phi_screw_eta_points"].get<int>(), 0);
  EXPECT_TRUE(p["phi_screw_eta_std_error"].is_null()) << p.dump();
  EXPECT_TRUE(p["rf_crit_dem"].is_null()) << p.dump();  // none, not 0
  EXPECT_TRUE(alarms_with_code(samples, kDemCalibrated).empty());
  ASSERT_EQ(screen.exit_code, 0) << screen.err;
  EXPECT_NE(screen.out.find("phi_gap 0.55 (powder file)   phi_screw_eta 0.243 (powder file)   RF_crit(DEM) none"),
            std::string::npos)
      << screen.out;
}

TEST_F(DemDaemon, BadMeasuredPointsFileIsRefusedAtStartNamingFileLineAndField) {
  const fs::path csv = dir_ / "measured.csv";
  std::ofstream(csv) << "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n20,100,3,2.3,0\n20,100,3,lots,0\n";
  set("dem.measured_points_file", csv.string());
  write_config();
  const auto r = run_process({kBin + "/afsd-feederd", "--config", config(), "--duration-s", "5"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(csv.string() + ":3: mfr_g_s: 'lots' is not a number; allowed 0 <= value <= 10000 g/s"),
            std::string::npos)
      << r.err;
}

// A powder too fine for the case at its real size (powder C: D50 0.098 mm, tens of millions of
// particles even in the reduced bed) is refused once with 0xA054 instead of settling for hours, and
// the DEM thread goes on with the next powder's points.
TEST_F(DemDaemon, APowderTooFineForTheCaseIsRefusedOnceAndTheNextPowderRuns) {
  start();
  start_monitor();
  ok({"powder", "C"});
  feed_at("60", "10");
  ASSERT_TRUE(
      wait_for([](const std::vector<json>& s) { return !alarms_with_code(s, kDemPowderRefused).empty(); }, kDemWaitS))
      << read_text(dir_ / "daemon.err");
  ok({"disable"});
  ok({"powder", "A"});
  feed_at("60", "10");
  ASSERT_TRUE(wait_for([](const std::vector<json>& s) { return !of_topic(s, "dem_result").empty(); }, kDemWaitS))
      << read_text(dir_ / "daemon.err");
  const auto samples = samples_after(0.5);
  const auto refused = alarms_with_code(samples, kDemPowderRefused);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(refused[0]["severity"], "warning");
  EXPECT_EQ(refused[0]["field"], "max_bed_particles");
  const std::string message = refused[0]["message"];
  EXPECT_NE(message.find("no DEM for powder C"), std::string::npos) << message;
  EXPECT_NE(message.find("dem.max_bed_particles 100000"), std::string::npos) << message;
  EXPECT_TRUE(alarms_with_code(samples, kDemFailed).empty());
  const auto results = of_topic(samples, "dem_result");
  EXPECT_EQ(results.front()["powder_name"], "A");
  const std::string log = read_text(dir_ / "daemon.err");
  EXPECT_EQ(log.find("settling it first"), std::string::npos) << "no bed was poured: " << log;
}

TEST_F(DemDaemon, DemFailureLeavesTheDaemonOnTheModelWithAnAlarm) {
  // A file where the cache directory should be: the DEM thread cannot settle or load a bed.
  const fs::path not_a_dir = dir_ / "cache-is-a-file";
  std::ofstream(not_a_dir) << "not a directory\n";
  set("dem.cache_dir", not_a_dir.string());
  start();
  start_monitor();
  feed_at("60", "20");
  ASSERT_TRUE(wait_for([](const std::vector<json>& s) { return !alarms_with_code(s, kDemFailed).empty(); }, 60.0))
      << read_text(dir_ / "daemon.err");
  sleep_s(2.0);
  ASSERT_TRUE(daemon_->running());
  ok({"set", "--omega-rpm", "80"});  // still steered, on the model alone
  EXPECT_TRUE(wait_for_sample(
      "setpoint", [](const json& s) { return std::abs(s["omega_cmd_rpm"].get<double>() - 80.0) < 1e-6; }, 20.0));
  const auto samples = samples_after(0.5);
  const json alarm = alarms_with_code(samples, kDemFailed).front();
  EXPECT_EQ(alarm["severity"], "error");
  EXPECT_EQ(alarm["source"], "dem");
  EXPECT_NE(alarm["message"].get<std::string>().find("cache-is-a-file"), std::string::npos) << alarm.dump();
  EXPECT_NE(alarm["message"].get<std::string>().find("on the model alone"), std::string::npos) << alarm.dump();
  EXPECT_NEAR(of_topic(samples, "setpoint").back()["omega_cmd_rpm"].get<double>(), 80.0, 1e-6);
  EXPECT_TRUE(of_topic(samples, "dem_result").empty());
  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait(), 0);
}

TEST_F(DemDaemon, SigtermCancelsARunningPointAndJoinsPromptly) {
  // A long point (the same settled bed: duration does not shape it), so SIGTERM finds it running.
  set("dem.duration_s", 30.0);
  start();
  const double stop_s = sigterm_once_the_dem_runs();
  std::cout << "SIGTERM to exit with a DEM point running: " << stop_s << " s\n";
  EXPECT_LT(stop_s, 10.0);
  const std::string log = read_text(dir_ / "daemon.err");
  EXPECT_EQ(log.find("DEM stopped"), std::string::npos) << log;
  EXPECT_EQ(log.find("dem: case 1"), std::string::npos) << log;  // cancelled, not finished
  daemon_.reset();
}

TEST_F(DemDaemon, SigtermDuringASettleStopsItAndLeavesNoBed) {
  // An empty cache: the first point settles a bed first (minutes), which SIGTERM must not wait for.
  const fs::path cache = dir_ / "empty-cache";
  set("dem.cache_dir", cache.string());
  start();
  const double stop_s = sigterm_once_the_dem_runs();
  std::cout << "SIGTERM to exit with a bed settling: " << stop_s << " s\n";
  EXPECT_LT(stop_s, 10.0);
  ASSERT_TRUE(fs::is_directory(cache));
  EXPECT_TRUE(fs::is_empty(cache));  // no bed, no half-written file
  EXPECT_EQ(read_text(dir_ / "daemon.err").find("DEM stopped"), std::string::npos);
  daemon_.reset();
}

TEST_F(DemDaemon, RemoteWorkersShareRequestsRoundRobinAndOneKilledMidRunIsReplaced) {
  // Points long enough to kill a worker in the middle of one.
  set("dem.mode", "remote");
  set("dem.remote_timeout_s", 600);
  set("dem.duration_s", 0.06);
  write_config();
  std::map<std::string, std::unique_ptr<BackgroundProcess>> workers;
  for (const std::string name : {"w1", "w2"}) {
    workers[name] = std::make_unique<BackgroundProcess>(
        std::vector<std::string>{kBin + "/afsd-dem", "worker", "--config", config(), "--name", name},
        (dir_ / (name + ".out")).string(), (dir_ / (name + ".err")).string());
  }
  auto worker_of = [&](int request) {  // the worker that started `request`; empty: none yet
    for (const auto& [name, w] : workers) {
      if (read_text(dir_ / (name + ".err")).find("request " + std::to_string(request) + " from") != std::string::npos) {
        return name;
      }
    }
    return std::string();
  };
  auto result_of = [&](int request, const std::string& worker) {
    return wait_for(
        [&](const std::vector<json>& s) {
          for (const auto& r : of_topic(s, "dem_result")) {
            if (r["request_id"].get<int>() == request && r["worker_name"] == worker) return true;
          }
          return false;
        },
        kDemWaitS);
  };
  start();
  start_monitor();

  // Two points, one after the other: one to each worker.
  feed_at("100", "20");
  ASSERT_TRUE(wait_for([&](const std::vector<json>&) { return !worker_of(1).empty(); }, 60.0))
      << read_text(dir_ / "daemon.err");
  ASSERT_TRUE(result_of(1, worker_of(1))) << read_text(dir_ / "daemon.err");
  ok({"set", "--omega-rpm", "60"});
  ASSERT_TRUE(wait_for([&](const std::vector<json>&) { return !worker_of(2).empty(); }, 60.0))
      << read_text(dir_ / "daemon.err");
  const std::string second = worker_of(2);
  EXPECT_NE(second, worker_of(1));
  ASSERT_TRUE(result_of(2, second)) << read_text(dir_ / "daemon.err");

  // The third goes round to the first worker again: kill it while it runs the point.
  ok({"set", "--omega-rpm", "90"});
  ASSERT_TRUE(wait_for([&](const std::vector<json>&) { return !worker_of(3).empty(); }, 60.0))
      << read_text(dir_ / "daemon.err");
  const std::string killed = worker_of(3);
  const std::string other = killed == "w1" ? "w2" : "w1";
  EXPECT_EQ(killed, worker_of(1));
  workers[killed]->signal(SIGKILL);
  workers[killed]->wait();
  ASSERT_TRUE(result_of(3, other)) << read_text(dir_ / "daemon.err") << read_text(dir_ / (other + ".err"));

  const auto samples = samples_after(0.5);
  EXPECT_EQ(of_topic(samples, "dem_result").size(), 3u);
  const auto lost = alarms_with_code(samples, kDemWorkerLost);
  ASSERT_FALSE(lost.empty());
  EXPECT_NE(lost.front()["message"].get<std::string>().find("'" + killed + "'"), std::string::npos)
      << lost.front().dump();
  EXPECT_EQ(lost.front()["severity"], "warning");
  const std::string log = read_text(dir_ / "daemon.err");
  EXPECT_NE(log.find("request 3 to worker '" + other + "'"), std::string::npos) << log;
  EXPECT_NE(read_text(dir_ / (other + ".err")).find("request 3 done"), std::string::npos);
  for (const auto& r : of_topic(samples, "dem_result")) loop_while_dem_ran(samples, r);
}

}  // namespace
