// The DDS tools as real processes against a bridge in this test: afsd-monitor --json sees what the
// bridge publishes, under the IDL field names; afsd-cmd gets the daemon's verdict as its exit status.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "daemon/dds/dds_bridge.hpp"
#include "dds_test_support.hpp"
#include "tests/support/process.hpp"

namespace afsd::dds {
namespace {

const std::string kBin = AFSD_BIN_DIR;

config::DdsConfig test_config(long domain_id) {
  config::DdsConfig c;
  c.domain_id = domain_id;
  c.telemetry_rate_hz = 50.0;
  c.health_rate_hz = 10.0;
  c.clean_shm_on_start = false;  // parallel test processes: see test_dds_bridge.cpp
  return c;
}

// Field names of `struct name { ... };` in an idl/ file, in order.
std::vector<std::string> idl_fields(const std::string& file, const std::string& name) {
  std::ifstream in(std::string(AFSD_SOURCE_DIR) + "/idl/" + file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  const auto begin = all.find("struct " + name + " {");
  const auto end = all.find("};", begin);
  if (begin == std::string::npos || end == std::string::npos) return {};
  // Each field is "<type> <name>;" on its own line, maybe with "@key" and a trailing comment.
  std::istringstream body(all.substr(begin, end - begin));
  std::vector<std::string> fields;
  std::string line;
  while (std::getline(body, line)) {
    const auto semicolon = line.find(';');
    if (semicolon == std::string::npos || line.find("//") < semicolon) continue;
    const std::string declaration = line.substr(0, semicolon);
    fields.push_back(declaration.substr(declaration.find_last_of(' ') + 1));
  }
  return fields;
}

std::set<std::string> keys_without_topic(const nlohmann::json& j) {
  std::set<std::string> keys;
  for (const auto& [key, value] : j.items()) {
    if (key != "topic") keys.insert(key);
  }
  return keys;
}

// Publishes the loop's telemetry every 10 ms until stopped, as the daemon would.
class FakeLoop {
 public:
  explicit FakeLoop(DdsBridge& bridge) : thread_([this, &bridge] { run(bridge); }) {}
  ~FakeLoop() {
    stop_ = true;
    thread_.join();
  }

 private:
  void run(DdsBridge& bridge) {
    for (std::uint64_t cycle = 1; !stop_; ++cycle) {
      SetpointSample s;
      s.cycle = cycle;
      s.omega_asked_rpm = 100.0;
      s.omega_cmd_rpm = 64.0;
      s.u_cmd_mm_s = 5.0;
      s.clamp_reason = ClampReason::kJamMargin;
      bridge.push_setpoint(s);
      PredictionSample p;
      p.rf = 4.0;
      p.rf_crit = 5.0;
      p.omega_jam_rpm = 80.0;
      p.margin = 0.2;
      p.mfr_g_s = 0.42;
      p.phi_gap = 0.749;  // fitted; phi_screw_eta the powder file's; RF_crit(DEM) none (NaN)
      p.phi_gap_fitted = true;
      p.phi_gap_points = 6;
      p.phi_gap_std_error = 0.012;
      p.phi_screw_eta = 0.243;
      bridge.push_prediction(p);
      DriveStateSample d;
      d.node_id = 1;
      d.torque_percent = 35.0;
      d.cia402_state = Cia402State::kOperationEnabled;
      bridge.push_drive_state(d);
      LoopHealthSample h;
      h.wake_latency_p99_us = 42.0;
      h.cycles = cycle;
      bridge.push_health(h);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::vector<nlohmann::json> json_lines(const std::string& out) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  }
  return lines;
}

TEST(AfsdMonitor, JsonStreamCarriesPublishedSamplesUnderIdlNames) {
  DdsBridge bridge(test_config(191));
  FakeLoop loop(bridge);
  const test::ProcessResult r =
      test::run_process({kBin + "/afsd-monitor", "--json", "--domain-id", "191", "--duration-s", "6"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::map<std::string, nlohmann::json> last_by_topic;
  for (const auto& j : json_lines(r.out)) last_by_topic[j.at("topic").get<std::string>()] = j;
  ASSERT_TRUE(last_by_topic.count("setpoint")) << r.out;
  ASSERT_TRUE(last_by_topic.count("prediction")) << r.out;
  ASSERT_TRUE(last_by_topic.count("drive_state")) << r.out;
  ASSERT_TRUE(last_by_topic.count("loop_health")) << r.out;

  const nlohmann::json& s = last_by_topic["setpoint"];
  EXPECT_DOUBLE_EQ(s.at("omega_asked_rpm").get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(s.at("omega_cmd_rpm").get<double>(), 64.0);
  EXPECT_DOUBLE_EQ(s.at("u_cmd_mm_s").get<double>(), 5.0);
  EXPECT_EQ(s.at("clamp_reason"), "jam_margin");
  const nlohmann::json& p = last_by_topic["prediction"];
  EXPECT_DOUBLE_EQ(p.at("rf").get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(p.at("rf_crit").get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(p.at("omega_jam_rpm").get<double>(), 80.0);
  EXPECT_DOUBLE_EQ(p.at("margin").get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(p.at("mfr_g_s").get<double>(), 0.42);
  EXPECT_TRUE(p.at("phi_gap_fitted").get<bool>());
  EXPECT_EQ(p.at("phi_gap_points").get<int>(), 6);
  EXPECT_DOUBLE_EQ(p.at("phi_gap_std_error").get<double>(), 0.012);
  EXPECT_FALSE(p.at("phi_screw_eta_fitted").get<bool>());
  EXPECT_TRUE(p.at("phi_screw_eta_std_error").is_null()) << p.dump();
  EXPECT_TRUE(p.at("rf_crit_dem").is_null()) << p.dump();  // none yet, not 0
  EXPECT_EQ(last_by_topic["drive_state"].at("cia402_state"), "operation_enabled");

  // Exactly the IDL's fields, by name: nothing renamed, nothing missing.
  const auto names = [](const std::vector<std::string>& v) { return std::set<std::string>(v.begin(), v.end()); };
  EXPECT_EQ(keys_without_topic(s), names(idl_fields("feeder.idl", "FeederSetpoint")));
  EXPECT_EQ(keys_without_topic(p), names(idl_fields("feeder.idl", "FeederPrediction")));
  EXPECT_EQ(keys_without_topic(last_by_topic["drive_state"]), names(idl_fields("drive.idl", "DriveState")));
  EXPECT_EQ(keys_without_topic(last_by_topic["loop_health"]), names(idl_fields("health.idl", "LoopHealth")));
}

TEST(AfsdMonitor, OncePrintsOneSnapshotAndExits) {
  DdsBridge bridge(test_config(192));
  FakeLoop loop(bridge);
  const test::ProcessResult r =
      test::run_process({kBin + "/afsd-monitor", "--once", "--json", "--domain-id", "192", "--duration-s", "30"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::map<std::string, int> per_topic;
  for (const auto& j : json_lines(r.out)) ++per_topic[j.at("topic").get<std::string>()];
  // One of each steady topic: the newest, not a stream.
  EXPECT_EQ(per_topic["setpoint"], 1);
  EXPECT_EQ(per_topic["prediction"], 1);
  EXPECT_EQ(per_topic["loop_health"], 1);
  EXPECT_EQ(per_topic["drive_state"], 1);

  const test::ProcessResult screen = test::run_process({kBin + "/afsd-monitor", "--once", "--domain-id", "192"});
  ASSERT_EQ(screen.exit_code, 0) << screen.err;
  EXPECT_NE(screen.out.find("RF 4.00 / RF_crit 5.00"), std::string::npos) << screen.out;
  EXPECT_NE(screen.out.find("clamp jam_margin"), std::string::npos) << screen.out;
  EXPECT_NE(screen.out.find("phi_gap 0.749 +- 0.012 (fitted, 6 points)   phi_screw_eta 0.243 (powder file)   "
                            "RF_crit(DEM) none"),
            std::string::npos)
      << screen.out;
}

TEST(AfsdMonitor, OnceWithNothingPublishedFails) {
  const test::ProcessResult r =
      test::run_process({kBin + "/afsd-monitor", "--once", "--domain-id", "193", "--duration-s", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no samples"), std::string::npos) << r.err;
}

// Answers commands as a daemon would: omega above 120 rpm is rejected with the field named.
class FakeDaemon {
 public:
  explicit FakeDaemon(DdsBridge& bridge) : thread_([this, &bridge] { run(bridge); }) {}
  ~FakeDaemon() {
    stop_ = true;
    thread_.join();
  }
  std::vector<CommandSample> received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

 private:
  void run(DdsBridge& bridge) {
    while (!stop_) {
      CommandSample c;
      while (bridge.pop_command(c)) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          received_.push_back(c);
        }
        if (c.kind == CommandKind::kSet && c.target_mode == TargetMode::kOmega && c.omega_target_rpm > 120.0) {
          bridge.push_reply(make_reply(c, false, "omega_target_rpm", "above omega_max_rpm 120 rpm"));
        } else {
          bridge.push_reply(make_reply(c, true));
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  std::mutex mutex_;
  std::vector<CommandSample> received_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(AfsdCmd, AcceptedCommandExitsZeroAndCarriesItsFields) {
  DdsBridge bridge(test_config(194));
  FakeDaemon daemon(bridge);
  const test::ProcessResult r = test::run_process(
      {kBin + "/afsd-cmd", "--domain-id", "194", "--timeout-s", "30", "set", "--omega-rpm", "80", "--u-mm-s", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "accepted\n");
  const auto got = daemon.received();
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].kind, CommandKind::kSet);
  EXPECT_EQ(got[0].target_mode, TargetMode::kOmega);
  EXPECT_DOUBLE_EQ(got[0].omega_target_rpm, 80.0);
  EXPECT_TRUE(got[0].u_target_given);
  EXPECT_DOUBLE_EQ(got[0].u_target_mm_s, 20.0);
  EXPECT_NE(got[0].sender.view().find("afsd-cmd@"), std::string_view::npos);

  const test::ProcessResult gap =
      test::run_process({kBin + "/afsd-cmd", "--domain-id", "194", "--timeout-s", "30", "gap", "--gap-mm", "2.5"});
  ASSERT_EQ(gap.exit_code, 0) << gap.err;
  const test::ProcessResult powder =
      test::run_process({kBin + "/afsd-cmd", "--domain-id", "194", "--timeout-s", "30", "powder", "B"});
  ASSERT_EQ(powder.exit_code, 0) << powder.err;
  const auto all = daemon.received();
  ASSERT_EQ(all.size(), 3U);
  EXPECT_EQ(all[1].kind, CommandKind::kSetGap);
  EXPECT_DOUBLE_EQ(all[1].gap_mm, 2.5);
  EXPECT_EQ(all[2].kind, CommandKind::kSetPowder);
  EXPECT_EQ(all[2].powder_name.view(), "B");
}

TEST(AfsdCmd, RejectedCommandExitsNonZeroWithTheReason) {
  DdsBridge bridge(test_config(195));
  FakeDaemon daemon(bridge);
  const test::ProcessResult r =
      test::run_process({kBin + "/afsd-cmd", "--domain-id", "195", "--timeout-s", "30", "set", "--omega-rpm", "500"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("omega_target_rpm: above omega_max_rpm 120 rpm"), std::string::npos) << r.err;
}

TEST(AfsdCmd, NoDaemonTimesOut) {
  const test::ProcessResult r =
      test::run_process({kBin + "/afsd-cmd", "--domain-id", "196", "--timeout-s", "1", "enable"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no afsd-feederd"), std::string::npos) << r.err;
}

TEST(AfsdCmd, CommonOptionsAlsoComeAfterTheSubcommand) {
  const test::ProcessResult r =
      test::run_process({kBin + "/afsd-cmd", "enable", "--domain-id", "198", "--timeout-s", "1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no afsd-feederd on domain 198 within 1 s"), std::string::npos) << r.err;
}

TEST(AfsdCmd, ConflictingTargetsAreAUsageError) {
  const test::ProcessResult both =
      test::run_process({kBin + "/afsd-cmd", "--domain-id", "197", "set", "--omega-rpm", "80", "--mfr-g-s", "0.5"});
  EXPECT_NE(both.exit_code, 0);
  const test::ProcessResult none = test::run_process({kBin + "/afsd-cmd", "--domain-id", "197", "set"});
  EXPECT_NE(none.exit_code, 0);
}

}  // namespace
}  // namespace afsd::dds
