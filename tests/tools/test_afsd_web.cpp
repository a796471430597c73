// afsd-web as a real process against a real daemon on simulated drives, over real DDS, through a
// real HTTP client (httplib's): the JSON API, the event stream, commands and their token, the map,
// /metrics; its refusals at start; and the page in a real browser (tests/tools/web_dashboard.py,
// headless Chromium through Selenium), whose screenshots stay in build/test-artefacts/afsd-web/.
#include <httplib.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <optional>
#include <regex>
#include <thread>

#include "tests/support/daemon_fixture.hpp"
#include "tests/support/prometheus_text.hpp"

namespace afsd::test {
namespace {

constexpr const char* kToken = "web-test-token-5b1e";
constexpr std::uint32_t kCommandRejected = 0xA020;

// afsd-web on any free loopback port, beside the fixture's daemon.
class Web : public Daemon {
 protected:
  void TearDown() override {
    for (auto& w : webs_) {
      w->signal(SIGTERM);
      EXPECT_EQ(w->wait(), 0) << "afsd-web did not stop cleanly on SIGTERM";
    }
    if (HasFailure()) {
      for (std::size_t i = 0; i < webs_.size(); ++i) {
        std::cerr << "---- afsd-web " << i << " ----\n" << read_text(dir_ / ("web" + std::to_string(i) + ".err"));
      }
    }
    webs_.clear();
    Daemon::TearDown();
  }

  std::string token_file() {
    const fs::path p = dir_ / "token";
    if (!fs::exists(p)) std::ofstream(p) << kToken << "\n";
    return p.string();
  }

  // Starts afsd-web with `args` and returns its port, once it says where it listens.
  int start_web(std::vector<std::string> args) {
    const std::size_t i = webs_.size();
    args.insert(args.begin(), {kBin + "/afsd-web", "--config", config(), "--listen", "127.0.0.1:0"});
    const fs::path out = dir_ / ("web" + std::to_string(i) + ".out");
    webs_.push_back(std::make_unique<BackgroundProcess>(args, out.string(),
                                                        (dir_ / ("web" + std::to_string(i) + ".err")).string()));
    static const std::regex listening(R"(listening on http://127\.0\.0\.1:([0-9]+)/)");
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < until && webs_.back()->running()) {
      std::smatch m;
      const std::string text = read_text(out);
      if (std::regex_search(text, m, listening)) return std::stoi(m[1]);
      sleep_s(0.05);
    }
    ADD_FAILURE() << "afsd-web did not start: " << read_text(dir_ / ("web" + std::to_string(i) + ".err"));
    return -1;
  }

  // Polls GET `path` until `done` holds for its JSON, up to `timeout_s`; the last JSON seen.
  static std::optional<json> poll(httplib::Client& http, const std::string& path,
                                  const std::function<bool(const json&)>& done, double timeout_s = 20.0) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < until) {
      const auto r = http.Get(path);
      if (r && r->status == 200) {
        json j = json::parse(r->body);
        if (done(j)) return j;
      }
      sleep_s(0.1);
    }
    return std::nullopt;
  }

  static httplib::Result post(httplib::Client& http, const json& body, const std::optional<std::string>& token) {
    httplib::Headers headers;
    if (token) headers.emplace("X-Afsd-Token", *token);
    return http.Post("/api/command", headers, body.dump(), "application/json");
  }

  std::vector<std::unique_ptr<BackgroundProcess>> webs_;
};

bool has_active(const json& alarms, std::uint32_t code) {
  return std::any_of(alarms["active"].begin(), alarms["active"].end(),
                     [&](const json& a) { return a["code"] == code; });
}

TEST_F(Web, LiveStateCommandsWithTheTokenAlarmsEventsMapAndMetrics) {
  start();
  const int port = start_web({"--allow-commands", "--token-file", token_file()});
  ASSERT_GT(port, 0);
  httplib::Client http("127.0.0.1", port);
  http.set_read_timeout(30, 0);

  const auto page = http.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<script src=\"/app.js\""), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'self'"), std::string::npos);
  ASSERT_TRUE(http.Get("/app.js"));
  EXPECT_EQ(http.Get("/app.js")->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(json::parse(http.Get("/api/info")->body)["commands_allowed"], true);

  ASSERT_TRUE(poll(http, "/api/state", [](const json& s) {
    return s["setpoint"].is_object() && s["prediction"].is_object() && s["configuration"].is_object() &&
           s["drives"].size() == 2;
  })) << "no state from the daemon";

  // The event stream carries the samples as afsd-monitor --json writes them.
  std::atomic<bool> streamed{false};
  std::thread stream([&] {
    httplib::Client events("127.0.0.1", port);
    std::string text;
    events.Get("/api/events", [&](const char* data, std::size_t n) {
      text.append(data, n);
      if (text.find("data: {") != std::string::npos && text.find("\"topic\":\"setpoint\"") != std::string::npos &&
          text.find("\"omega_cmd_rpm\"") != std::string::npos) {
        streamed = true;
      }
      return !streamed;
    });
  });

  // No token, a wrong one, a malformed body: refused before anything reaches the daemon.
  auto refused = post(http, {{"command", "enable"}}, std::nullopt);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 401) << refused->body;
  EXPECT_NE(json::parse(refused->body)["error"].get<std::string>().find("token"), std::string::npos);
  EXPECT_EQ(post(http, {{"command", "enable"}}, std::string(kToken) + "x")->status, 401);
  EXPECT_EQ(post(http, {{"command", "jump"}}, std::string(kToken))->status, 400);
  EXPECT_EQ(post(http, {{"command", "set"}, {"omega_rpm", 1}, {"mfr_g_s", 1}}, std::string(kToken))->status, 400);
  const auto state = json::parse(http.Get("/api/state")->body);
  EXPECT_EQ(state["setpoint"]["enabled"], false) << "a refused enable reached the daemon";

  // With the token: the daemon's reply, accepted or rejected, comes back.
  auto enabled = post(http, {{"command", "enable"}}, std::string(kToken));
  ASSERT_TRUE(enabled);
  ASSERT_EQ(enabled->status, 200) << enabled->body;
  EXPECT_EQ(json::parse(enabled->body)["accepted"], true) << enabled->body;
  auto set = post(http, {{"command", "set"}, {"omega_rpm", 40.0}, {"u_mm_s", 10.0}}, std::string(kToken));
  ASSERT_EQ(set->status, 200) << set->body;
  ASSERT_EQ(json::parse(set->body)["accepted"], true) << set->body;
  ASSERT_TRUE(poll(http, "/api/state", [](const json& s) {
    return std::abs(s["setpoint"]["omega_cmd_rpm"].get<double>() - 40.0) < 0.01 &&
           std::abs(s["setpoint"]["u_cmd_mm_s"].get<double>() - 10.0) < 0.01;
  })) << http.Get("/api/state")->body;

  const json history = json::parse(http.Get("/api/history")->body);
  ASSERT_FALSE(history.empty());
  EXPECT_TRUE(history.back()["omega_cmd_rpm"].is_number()) << history.back();

  auto rejected = post(http, {{"command", "set"}, {"omega_rpm", -5.0}}, std::string(kToken));
  ASSERT_EQ(rejected->status, 200) << rejected->body;
  const json reply = json::parse(rejected->body);
  EXPECT_EQ(reply["accepted"], false);
  EXPECT_FALSE(reply["reason"].get<std::string>().empty()) << rejected->body;
  ASSERT_TRUE(poll(http, "/api/alarms", [](const json& a) { return has_active(a, kCommandRejected); }))
      << "the rejected command's alarm is not active";
  auto ack = post(http, {{"command", "ack-alarm"}, {"code", kCommandRejected}}, std::string(kToken));
  ASSERT_EQ(ack->status, 200) << ack->body;
  EXPECT_EQ(json::parse(ack->body)["accepted"], true) << ack->body;
  ASSERT_TRUE(poll(http, "/api/alarms", [](const json& a) { return !has_active(a, kCommandRejected); }))
      << "the acknowledged alarm is still active";

  // The map as afsd-model map draws it, with where it puts U and omega.
  const auto map = http.Get("/api/map");
  ASSERT_TRUE(map);
  ASSERT_EQ(map->status, 200) << map->body;
  const json m = json::parse(map->body);
  EXPECT_EQ(m["svg"].get<std::string>().rfind("<?xml", 0), 0U);
  EXPECT_EQ(m["x"]["quantity"], "u_mm_s");
  EXPECT_EQ(m["y"]["quantity"], "omega_rpm");
  EXPECT_LT(m["plot_area_px"]["left"].get<double>(), m["plot_area_px"]["right"].get<double>());
  EXPECT_EQ(m["powder"], state["prediction"]["powder_name"]);

  // /metrics in the Prometheus text format, with the values the daemon published.
  const auto metrics = http.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->get_header_value("Content-Type").rfind("text/plain; version=0.0.4", 0), 0U);
  const PrometheusText p = parse_prometheus(metrics->body);
  for (const auto& [name, type] : p.types) EXPECT_EQ(type == "counter", name.ends_with("_total")) << name;
  EXPECT_NEAR(p.samples.at("afsd_screw_omega_radians_per_second{kind=\"commanded\"}"), 40.0 * std::numbers::pi / 30.0,
              1e-9);
  EXPECT_NEAR(p.samples.at("afsd_traverse_speed_meters_per_second{kind=\"commanded\"}"), 10e-3, 1e-12);
  EXPECT_GT(p.samples.at("afsd_loop_cycles_total"), 0.0);
  EXPECT_EQ(p.types.at("afsd_loop_overruns_total"), "counter");
  EXPECT_EQ(p.types.at("afsd_loop_wake_latency_seconds"), "gauge");
  EXPECT_GE(p.samples.at("afsd_alarms_raised_total{code=\"0xA020\",severity=\"warning\"}"), 1.0);
  EXPECT_EQ(p.samples.at("afsd_feeder_enabled"), 1.0);
  EXPECT_GT(p.samples.at("afsd_rf_crit"), 0.0);
  EXPECT_EQ(p.samples.count("afsd_drive_velocity_radians_per_second{node=\"1\",role=\"screw\"}") +
                p.samples.count("afsd_drive_velocity_radians_per_second{node=\"2\",role=\"traverse\"}"),
            2U)
      << metrics->body;
  EXPECT_EQ(p.samples.at("afsd_dem_points_total"), 0.0);  // dem: off in this test
  EXPECT_EQ(p.samples.count("afsd_calibration_version"), 1U);

  // A page of another site reaching 127.0.0.1 under its own name is refused.
  const auto rebound = http.Get("/api/state", {{"Host", "evil.example:" + std::to_string(port)}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);

  stream.join();
  EXPECT_TRUE(streamed) << "no setpoint on /api/events";
}

TEST_F(Web, ReadOnlyWithoutAllowCommands) {
  write_config();
  const int port = start_web({"--domain-id", std::to_string(domain_)});
  ASSERT_GT(port, 0);
  httplib::Client http("127.0.0.1", port);
  EXPECT_EQ(json::parse(http.Get("/api/info")->body)["commands_allowed"], false);
  const auto r = post(http, {{"command", "enable"}}, std::string(kToken));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_NE(json::parse(r->body)["error"].get<std::string>().find("read-only"), std::string::npos) << r->body;
  EXPECT_EQ(http.Get("/api/map")->status, 503);  // no daemon here
}

TEST_F(Web, RefusesToStartWithoutATokenOrOnAnOpenAddress) {
  write_config();
  auto web = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {kBin + "/afsd-web", "--config", config()});
    return run_process(args);
  };
  struct Case {
    std::vector<std::string> args;
    const char* says;
  };
  std::ofstream(dir_ / "empty") << "\n";
  for (const Case& c : std::vector<Case>{
           {{"--allow-commands"}, "--token-file"},
           {{"--allow-commands", "--token-file", (dir_ / "missing").string()}, "cannot be read"},
           {{"--allow-commands", "--token-file", (dir_ / "empty").string()}, "empty"},
           {{"--token-file", token_file()}, "--allow-commands"},
           {{"--listen", "0.0.0.0:0"}, "--allow-remote"},
           {{"--listen", "[::]:0"}, "--allow-remote"},
           {{"--listen", "localhost"}, "ADDR:PORT"},
       }) {
    const auto r = web(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args[0] << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
}

// The page in headless Chromium: live omega, the map's point, an alarm acknowledged, commands
// without a token refused, no controls when read-only. The script drives the browser; this test
// gives it the daemon and two afsd-web, one taking commands and one read-only.
TEST_F(Web, DashboardInABrowser) {
  start();
  const int port = start_web({"--allow-commands", "--token-file", token_file()});
  const int read_only_port = start_web({});
  ASSERT_GT(port, 0);
  ASSERT_GT(read_only_port, 0);
  const fs::path artefacts = fs::path(AFSD_BINARY_DIR) / "test-artefacts" / "afsd-web";
  fs::create_directories(artefacts);
  const auto r =
      run_process({"/usr/bin/python3", std::string(AFSD_SOURCE_DIR) + "/tests/tools/web_dashboard.py", "--url",
                   "http://127.0.0.1:" + std::to_string(port) + "/", "--read-only-url",
                   "http://127.0.0.1:" + std::to_string(read_only_port) + "/", "--token-file", token_file(),
                   "--afsd-cmd", kBin + "/afsd-cmd", "--config", config(), "--screenshots", artefacts.string()});
  std::cout << r.out;
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

}  // namespace
}  // namespace afsd::test
