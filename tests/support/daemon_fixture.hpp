// afsd-feederd as a real process on a private copy of the shipped config, with afsd-cmd to steer
// it and afsd-monitor --json to observe it over real DDS. Shared by the closed-loop tests
// (test_daemon_closed_loop.cpp, also built for HIL with AFSD_DAEMON_HIL) and the DEM tests.
#pragma once

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "tests/support/dem_config.hpp"
#include "tests/support/process.hpp"
#ifdef AFSD_DAEMON_HIL
#include "tests/support/vcan.hpp"
#endif

namespace afsd::test {

namespace fs = std::filesystem;
using nlohmann::json;

inline const std::string kBin = AFSD_BIN_DIR;
#ifdef AFSD_DAEMON_HIL
inline constexpr bool kHil = true;
#else
inline constexpr bool kHil = false;
#endif

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<json> read_samples(const fs::path& p) {
  std::vector<json> samples;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) samples.push_back(json::parse(line));
  }
  return samples;
}

inline std::vector<json> of_topic(const std::vector<json>& samples, const std::string& topic) {
  std::vector<json> out;
  for (const auto& s : samples) {
    if (s["topic"] == topic) out.push_back(s);
  }
  return out;
}

// The shipped config's edits for a User-Mode Linux guest, as (from, to) pairs: the drives in
// afsd-sim-drive on vcan0. The guest is one slow virtual CPU (every system call is a ptrace round
// trip) and can stall for hundreds of milliseconds on a busy host: a 100 Hz loop and SYNC, a 500 Hz
// plant and longer heartbeat timeouts (the daemon's of the drives, the drives' of the daemon) keep
// the guest's load and the test's verdicts apart.
inline std::vector<std::pair<std::string, std::string>> guest_config_edits() {
  return {{"  interface: sim ", "  interface: vcan0 "},
          {"  heartbeat_consumer_timeout_ms: 250", "  heartbeat_consumer_timeout_ms: 1000"},
          {"  loop_rate_hz: 500.0", "  loop_rate_hz: 100.0"},
          {"  sync_period_us: 2000 ", "  sync_period_us: 10000 "},
          {"  screw_consumer_timeout_ms: 300 ", "  screw_consumer_timeout_ms: 1000 "},
          {"  traverse_consumer_timeout_ms: 400 ", "  traverse_consumer_timeout_ms: 1200 "}};
}

inline void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// A private config directory, a daemon on it, and the tools pointed at it.
class Daemon : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fs::temp_directory_path() / ("afsd-daemon-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const fs::path shipped = fs::path(AFSD_SOURCE_DIR) / "config";
    fs::copy(shipped / "powders", dir_ / "powders", fs::copy_options::recursive);
    fs::copy_file(shipped / "fastdds-profile.xml", dir_ / "fastdds-profile.xml");
    config_text_ = read_text(shipped / "afsd-feeder.yaml");
    // A domain of its own per test process, so parallel tests do not hear each other.
    domain_ = 100 + static_cast<int>(::getpid() % 100);
    replace("  domain_id: 0 ", "  domain_id: " + std::to_string(domain_) + " ");
    config_text_ += "\n";
    if (kHil) {
      heartbeat_timeout_ms_ = 1000.0;
      loop_period_ms_ = 10.0;
      // DDS discovery between two participants in the guest takes seconds when it is slow.
      command_timeout_s_ = 60;
      for (const auto& [from, to] : guest_config_edits()) replace(from, to);
    } else {
      replace("simulation:\n", "simulation:\n  control_socket: " + (dir_ / "sim.sock").string() + "\n");
    }
  }
  void TearDown() override {
    if (daemon_) {
      daemon_->signal(SIGTERM);
      daemon_->wait();
    }
    if (HasFailure()) {
      std::cerr << "---- daemon log ----\n" << read_text(dir_ / "daemon.err") << "--------------------\n";
      for (const auto& a : of_topic(read_samples(dir_ / "monitor.jsonl"), "alarm")) std::cerr << a.dump() << "\n";
    }
    fs::remove_all(dir_);
  }

  void replace(const std::string& from, const std::string& to) {
    const auto at = config_text_.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    config_text_.replace(at, from.size(), to);
  }

  std::string config() const { return (dir_ / "afsd-feeder.yaml").string(); }

  void start(const std::vector<std::string>& env = {}) {
    std::ofstream(config()) << with_dem_section(config_text_, dem_section_);
    if (kHil) {
      // The plant in a process of its own on vcan0, as on the rig. Real drives have processors of
      // their own; in the guest's one virtual CPU the plant runs at SCHED_FIFO 70 (below the loop's
      // 80), so a tool starting up (afsd-cmd's DDS participant) cannot hold back its heartbeats.
      sim_drive_ = std::make_unique<BackgroundProcess>(
          std::vector<std::string>{"/usr/bin/chrt", "-f", "70", kBin + "/afsd-sim-drive", "--interface", "vcan0",
                                   "--config", config(), "--control", (dir_ / "sim.sock").string(), "--period-us",
                                   "2000"},
          (dir_ / "sim.out").string(), (dir_ / "sim.err").string());
      sleep_s(0.2);
    }
    start_daemon(env);
  }

  // The daemon alone (again, after it was killed): its log starts afresh.
  void start_daemon(const std::vector<std::string>& env = {}) {
    daemon_ =
        std::make_unique<BackgroundProcess>(std::vector<std::string>{kBin + "/afsd-feederd", "--config", config()},
                                            (dir_ / "daemon.out").string(), (dir_ / "daemon.err").string(), env);
    // Ready when the daemon says so in its log (READY=1 is checked on a notify socket elsewhere).
    for (int i = 0; i < 200 && read_text(dir_ / "daemon.err").find("] ready:") == std::string::npos; ++i) {
      ASSERT_TRUE(daemon_->running()) << read_text(dir_ / "daemon.err");
      sleep_s(0.05);
    }
    ASSERT_NE(read_text(dir_ / "daemon.err").find("] ready:"), std::string::npos);
  }

  afsd::test::ProcessResult cmd(std::vector<std::string> args) {
    args.insert(args.begin(),
                {kBin + "/afsd-cmd", "--config", config(), "--timeout-s", std::to_string(command_timeout_s_)});
    return run_process(args);
  }

  void ok(const std::vector<std::string>& args) {
    const auto r = cmd(args);
    ASSERT_EQ(r.exit_code, 0) << args[0] << ": " << r.err << r.out;
  }

  // The observer runs until the test has seen enough, so slow discovery (a loaded machine, User-Mode
  // Linux) cuts nothing short.
  void start_monitor() {
    monitor_samples_.clear();
    monitor_read_bytes_ = 0;
    monitor_ = std::make_unique<BackgroundProcess>(
        std::vector<std::string>{kBin + "/afsd-monitor", "--config", config(), "--json"},
        (dir_ / "monitor.jsonl").string(), (dir_ / "monitor.err").string());
    sleep_s(1.0);  // discovery
  }

  // Enables the drives as an operator does after a fault: again, up to `timeout_s`, while the daemon
  // refuses because the fault is still present (under User-Mode Linux a stalled guest can let the
  // heartbeats lapse once more right after a recovery). Any other refusal fails at once.
  void enable_once_the_fault_is_gone(double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (int refusals = 0;; ++refusals) {
      const auto r = cmd({"enable"});
      if (r.exit_code == 0) {
        if (refusals > 0) std::cout << "enable accepted after " << refusals << " refusal(s): " << r.out << "\n";
        return;
      }
      ASSERT_NE(r.err.find("is still present"), std::string::npos) << "enable: " << r.err << r.out;
      ASSERT_LT(std::chrono::steady_clock::now(), until) << "enable still refused: " << r.err;
      sleep_s(0.5);
    }
  }

  // What the monitor has written so far: the complete lines added since the last call are parsed
  // and kept (a line it is still writing waits for the next call).
  const std::vector<json>& monitor_samples() {
    std::ifstream in(dir_ / "monitor.jsonl");
    in.seekg(static_cast<std::streamoff>(monitor_read_bytes_));
    for (std::string line; std::getline(in, line) && !in.eof();) {
      monitor_read_bytes_ += line.size() + 1;
      if (!line.empty()) monitor_samples_.push_back(json::parse(line));
    }
    return monitor_samples_;
  }

  // Polls the monitor's samples until `done` holds for them, up to `timeout_s` or until the daemon
  // exits: the scenarios wait for states rather than fixed times, so a slow or stalled machine
  // delays a verdict instead of deciding it.
  bool wait_for(const std::function<bool(const std::vector<json>&)>& done, double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < until) {
      if (done(monitor_samples())) return true;
      if (!daemon_->running()) return false;
      sleep_s(0.2);
    }
    return false;
  }

  // Waits for a sample of `topic`, written after this call begins, for which `reached` holds.
  bool wait_for_sample(const std::string& topic, const std::function<bool(const json&)>& reached, double timeout_s) {
    return wait_for_sample_from(monitor_samples().size(), topic, reached, timeout_s);
  }

  // The same, counting samples from index `from` of monitor_samples(): for a state the daemon may
  // publish before the test gets to wait for it (right after SIGCONT, say).
  bool wait_for_sample_from(std::size_t from, const std::string& topic, const std::function<bool(const json&)>& reached,
                            double timeout_s) {
    return wait_for(
        [&](const std::vector<json>& samples) {
          return std::any_of(samples.begin() + static_cast<std::ptrdiff_t>(from), samples.end(),
                             [&](const json& s) { return s["topic"] == topic && reached(s); });
        },
        timeout_s);
  }

  // Watches `settle_s` longer, then stops the monitor and returns all it saw.
  std::vector<json> samples_after(double settle_s) {
    sleep_s(settle_s);
    monitor_->signal(SIGINT);
    EXPECT_EQ(monitor_->wait(), 0) << read_text(dir_ / "monitor.err");
    monitor_samples();
    return std::move(monitor_samples_);
  }

  // One fault command to the simulated drives.
  void sim(const std::string& command) {
    const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    (dir_ / "sim.sock").string().copy(addr.sun_path, sizeof(addr.sun_path) - 1);
    ASSERT_EQ(::sendto(fd, command.data(), command.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr),
              static_cast<ssize_t>(command.size()));
    ::close(fd);
  }

  fs::path dir_;
  std::string config_text_;
  // No DEM thread by default: it would compete for the cores with the loop (and, in User-Mode Linux,
  // with the guest's heartbeats); tests/daemon/test_daemon_dem.cpp sets a reduced DEM case here.
  std::string dem_section_ = "dem:\n  mode: off\n";
  int domain_ = 0;
  std::size_t monitor_read_bytes_ = 0;  // of monitor.jsonl, parsed into monitor_samples_
  std::vector<json> monitor_samples_;
  double heartbeat_timeout_ms_ = 250.0;  // canopen.heartbeat_consumer_timeout_ms of the test config
  double loop_period_ms_ = 2.0;          // 1 / control.loop_rate_hz
  int command_timeout_s_ = 10;           // afsd-cmd --timeout-s: discovery and the reply
  std::unique_ptr<BackgroundProcess> sim_drive_;
  std::unique_ptr<BackgroundProcess> daemon_;
  std::unique_ptr<BackgroundProcess> monitor_;
};

}  // namespace afsd::test
