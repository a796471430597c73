// afsd-web's parts without a network: where it may listen, the token, the Host check, what it keeps
// of the rig, the event stream's cursor and /metrics' text.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "config/feeder_config.hpp"
#include "tests/support/prometheus_text.hpp"
#include "tools/web/live_map.hpp"
#include "tools/web/metrics.hpp"
#include "tools/web/rig_state.hpp"
#include "tools/web/web_options.hpp"

namespace afsd::web {
namespace {

using nlohmann::json;

TEST(WebListen, TakesIpv4Ipv6AndLocalhostWithAPort) {
  std::string error;
  const auto v4 = parse_listen("127.0.0.1:8090", error);
  ASSERT_TRUE(v4) << error;
  EXPECT_EQ(v4->host, "127.0.0.1");
  EXPECT_EQ(v4->port, 8090);
  const auto v6 = parse_listen("[::1]:0", error);
  ASSERT_TRUE(v6) << error;
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->port, 0);
  EXPECT_TRUE(parse_listen("localhost:80", error));
  for (const char* bad :
       {"8090", "127.0.0.1", "127.0.0.1:", "127.0.0.1:70000", "127.0.0.1:80x", "example.org:80", "[::1:80", ":80"}) {
    EXPECT_FALSE(parse_listen(bad, error)) << bad;
    EXPECT_FALSE(error.empty()) << bad;
  }
}

TEST(WebListen, LoopbackIsThisHostOnly) {
  for (const char* local : {"127.0.0.1", "127.1.2.3", "::1", "localhost"}) EXPECT_TRUE(is_loopback(local)) << local;
  for (const char* remote : {"0.0.0.0", "::", "192.168.1.10", "10.0.0.1", "::ffff:192.168.1.1", "128.0.0.1"}) {
    EXPECT_FALSE(is_loopback(remote)) << remote;
  }
}

TEST(WebHost, OnlyHeadersNamingThisHostPass) {
  for (const char* local : {"127.0.0.1:8090", "localhost:8090", "localhost", "[::1]:8090", "127.0.0.1"}) {
    EXPECT_TRUE(host_header_is_local(local)) << local;
  }
  for (const char* other : {"evil.example:8090", "evil.example", "", "[::1", "192.168.1.10:8090"}) {
    EXPECT_FALSE(host_header_is_local(other)) << other;
  }
}

TEST(WebToken, EqualOnlyWhenEveryByteAndTheLengthAgree) {
  EXPECT_TRUE(constant_time_equal("s3cret-token", "s3cret-token"));
  EXPECT_FALSE(constant_time_equal("s3cret-tokem", "s3cret-token"));
  EXPECT_FALSE(constant_time_equal("s3cret", "s3cret-token"));
  EXPECT_FALSE(constant_time_equal("s3cret-token-and-more", "s3cret-token"));
  EXPECT_FALSE(constant_time_equal("", "s3cret-token"));
  // A longer guess that starts with the token is not the token.
  EXPECT_FALSE(constant_time_equal(std::string("s3cret-token") + '\0', "s3cret-token"));
}

TEST(WebToken, TheFirstLineOfTheFileAndNeverAnEmptyOne) {
  const auto dir = std::filesystem::temp_directory_path() / ("afsd-web-token-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "token") << "abc123\r\nsecond line\n";
  EXPECT_EQ(read_token_file((dir / "token").string()), "abc123");
  std::ofstream(dir / "empty") << "\n";
  EXPECT_THROW(read_token_file((dir / "empty").string()), std::runtime_error);
  EXPECT_THROW(read_token_file((dir / "missing").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

json alarm(std::uint32_t code, const char* source, const char* severity, bool active) {
  return {{"alarm_id", 1}, {"severity", severity}, {"code", code},     {"source", source},
          {"field", ""},   {"message", "m"},       {"active", active}, {"time_unix_ns", 1}};
}

TEST(WebRigState, AnAlarmIsActiveUntilItsCodeAndSourceAreCleared) {
  RigState state;
  state.add("alarm", alarm(0xA020, "command", "warning", true));
  state.add("alarm", alarm(0xA020, "other", "warning", true));
  state.add("alarm", alarm(0xA052, "dem", "info", true));  // info: never active
  auto s = state.snapshot();
  EXPECT_EQ(s.alarms["active"].size(), 2U);
  EXPECT_EQ(s.active_by_code[0xA020], 2U);
  EXPECT_EQ((s.raised_by_code[{0xA052, "info"}]), 1U);
  state.add("alarm", alarm(0xA020, "command", "info", false));
  s = state.snapshot();
  ASSERT_EQ(s.alarms["active"].size(), 1U);
  EXPECT_EQ(s.alarms["active"][0]["source"], "other");
  EXPECT_EQ(s.alarms["recent"].size(), 4U);
  EXPECT_EQ((s.raised_by_code[{0xA020, "warning"}]), 2U);
}

TEST(WebRigState, AStreamGetsEveryEventFromItsCursorOnAndSkipsWhatWasDropped) {
  RigState state;
  state.add("setpoint", {{"omega_cmd_rpm", 1.0}});
  std::uint64_t cursor = state.next_event();
  state.add("setpoint", {{"omega_cmd_rpm", 2.0}});
  state.add("drive_state", {{"node_id", 1}});
  const std::string text = state.events_from(cursor, std::chrono::milliseconds(0));
  EXPECT_EQ(text.find("\"omega_cmd_rpm\":1.0"), std::string::npos) << text;
  EXPECT_NE(text.find("data: {\"omega_cmd_rpm\":2.0,\"topic\":\"setpoint\"}\n\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\"topic\":\"drive_state\""), std::string::npos) << text;
  EXPECT_EQ(state.events_from(cursor, std::chrono::milliseconds(0)), "");
  std::uint64_t behind = 0;  // a stream further behind than the events kept starts at the oldest
  for (std::size_t i = 0; i < RigState::kEventsKept + 10; ++i) state.add("setpoint", {{"cycle", i}});
  const std::string kept = state.events_from(behind, std::chrono::milliseconds(0));
  EXPECT_EQ(behind, state.next_event());
  EXPECT_EQ(kept.find("\"cycle\":9,"), std::string::npos);
  EXPECT_NE(kept.find("\"cycle\":10,"), std::string::npos);
  state.stop();
  EXPECT_EQ(state.events_from(behind, std::chrono::milliseconds(1000)), "");
}

TEST(WebRigState, TheGraphsHistoryKeepsOnePointPerStepWithTheNewestPrediction) {
  RigState state;
  state.add("prediction", {{"rf", 2.0}, {"rf_crit", 5.0}});
  for (const std::uint64_t t_ms : {1000, 1100, 1250, 1300, 1500}) {
    state.add("setpoint", {{"time_unix_ns", t_ms * 1'000'000}, {"omega_cmd_rpm", static_cast<double>(t_ms)}});
  }
  const json h = state.history();
  ASSERT_EQ(h.size(), 3U) << h.dump();
  EXPECT_EQ(h[0]["omega_cmd_rpm"], 1000.0);
  EXPECT_EQ(h[1]["omega_cmd_rpm"], 1250.0);
  EXPECT_EQ(h[2]["omega_cmd_rpm"], 1500.0);
  EXPECT_EQ(h[2]["rf"], 2.0);
  EXPECT_EQ(h[2]["rf_crit"], 5.0);
  EXPECT_TRUE(h[2]["u_cmd_mm_s"].is_null());
}

TEST(WebMetrics, PrometheusNamesInBaseUnitsWithTotalCounters) {
  RigState state;
  state.add("setpoint", {{"enabled", true},
                         {"omega_asked_rpm", 60.0},
                         {"omega_cmd_rpm", 30.0},
                         {"omega_measured_rpm", 29.0},
                         {"omega_limit_rpm", 63.0},
                         {"u_asked_mm_s", 10.0},
                         {"u_cmd_mm_s", 10.0},
                         {"u_measured_mm_s", 9.5},
                         {"gap_mm", 3.0},
                         {"clamp_reason", "jam_margin"}});
  state.add("prediction", {{"rf", 4.0}, {"rf_crit", 5.0}, {"margin", 0.2}, {"model_version", 3}, {"mfr_g_s", 1.5}});
  state.add("loop_health", {{"cycles", 1000}, {"overruns", 2}, {"wake_latency_p99_us", 50.0}, {"period_us", 2000.0}});
  state.add("drive_state", {{"node_id", 1}, {"role", "screw"}, {"velocity_rpm", 600.0}, {"torque_percent", 25.0}});
  state.add("alarm", alarm(0xA020, "command", "warning", true));
  state.add("dem_result", {{"jammed", true}});
  const auto m = test::parse_prometheus(prometheus_text(state.snapshot()));
  for (const auto& [name, type] : m.types) {
    EXPECT_EQ(type == "counter", name.ends_with("_total")) << name << " is a " << type;
    EXPECT_TRUE(name.rfind("afsd_", 0) == 0) << name;
  }
  constexpr double kRadPerSPerRpm = 2.0 * std::numbers::pi / 60.0;
  EXPECT_DOUBLE_EQ(m.samples.at("afsd_screw_omega_radians_per_second{kind=\"commanded\"}"), 30.0 * kRadPerSPerRpm);
  EXPECT_DOUBLE_EQ(m.samples.at("afsd_traverse_speed_meters_per_second{kind=\"measured\"}"), 9.5e-3);
  EXPECT_DOUBLE_EQ(m.samples.at("afsd_gap_meters"), 3e-3);
  EXPECT_EQ(m.samples.at("afsd_clamp_reason{reason=\"jam_margin\"}"), 1.0);
  EXPECT_EQ(m.samples.at("afsd_rf"), 4.0);
  EXPECT_EQ(m.samples.at("afsd_jam_margin_ratio"), 0.2);
  EXPECT_EQ(m.samples.at("afsd_calibration_version"), 3.0);
  EXPECT_EQ(m.samples.at("afsd_loop_overruns_total"), 2.0);
  EXPECT_DOUBLE_EQ(m.samples.at("afsd_loop_wake_latency_seconds{stat=\"p99\"}"), 50e-6);
  EXPECT_DOUBLE_EQ(m.samples.at("afsd_drive_velocity_radians_per_second{node=\"1\",role=\"screw\"}"),
                   600.0 * kRadPerSPerRpm);
  EXPECT_EQ(m.samples.at("afsd_drive_torque_ratio{node=\"1\",role=\"screw\"}"), 0.25);
  EXPECT_EQ(m.samples.at("afsd_alarms_active{code=\"0xA020\"}"), 1.0);
  EXPECT_EQ(m.samples.at("afsd_alarms_raised_total{code=\"0xA020\",severity=\"warning\"}"), 1.0);
  EXPECT_EQ(m.samples.at("afsd_dem_points_total"), 1.0);
  EXPECT_EQ(m.samples.at("afsd_dem_points_jammed_total"), 1.0);
}

TEST(WebMetrics, TopicsNotYetSeenAreLeftOut) {
  RigState state;
  const auto m = test::parse_prometheus(prometheus_text(state.snapshot()));
  EXPECT_EQ(m.samples.count("afsd_rf"), 0U);
  EXPECT_EQ(m.samples.count("afsd_feeder_enabled"), 0U);
  EXPECT_EQ(m.samples.at("afsd_web_dds_samples_total"), 0.0);
}

TEST(WebMap, DrawnForTheDaemonsModelWithTheDemPointsAtItsGapAndAgainOnlyWhenThatChanges) {
  LiveMap map(config::load_feeder_config(std::string(AFSD_SOURCE_DIR) + "/config/afsd-feeder.yaml"));
  json state{{"configuration", nullptr}, {"prediction", nullptr}};
  EXPECT_EQ(map.picture(state, json::array()), nullptr) << "a map before the daemon's model is known";
  state["configuration"] = {{"funnel_inner_diameter_mm", 20.0},
                            {"blade_diameter_mm", 16.0},
                            {"shaft_diameter_mm", 8.0},
                            {"pitch_mm", 8.0},
                            {"blade_thickness_mm", 2.0},
                            {"powder_density_kg_m3", 2700.0},
                            {"powder_d50_mm", 0.91},
                            {"jam_margin_fraction", 0.2},
                            {"omega_max_rpm", 120.0},
                            {"u_max_mm_s", 30.0}};
  state["prediction"] = {
      {"powder_name", "A"}, {"gap_mm", 3.0}, {"rf_crit", 5.0}, {"phi_gap", 0.55}, {"phi_screw_eta", 0.243}};
  const json dem = json::array({{{"powder_name", "A"},
                                 {"gap_mm", 3.0},
                                 {"u_mm_s", 10.0},
                                 {"omega_rpm", 50.0},
                                 {"mfr_g_s", 1.0},
                                 {"jammed", false}},
                                {{"powder_name", "A"},
                                 {"gap_mm", 2.0},
                                 {"u_mm_s", 10.0},
                                 {"omega_rpm", 50.0},
                                 {"mfr_g_s", 1.0},
                                 {"jammed", false}}});
  const auto first = map.picture(state, dem);
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->svg.rfind("<?xml", 0), 0U);
  EXPECT_EQ(first->placement["points"], 1) << "only the DEM point at the gap in use";
  EXPECT_EQ(first->placement["x"]["quantity"], "u_mm_s");
  EXPECT_EQ(first->placement["width_px"], LiveMap::kWidthPx);
  EXPECT_EQ(map.picture(state, dem), first) << "drawn again with nothing changed";
  state["prediction"]["phi_gap"] = 0.6;  // a calibration
  const auto calibrated = map.picture(state, dem);
  EXPECT_NE(calibrated, first);
  EXPECT_EQ(calibrated->placement["phi_gap"], 0.6);
}

}  // namespace
}  // namespace afsd::web
