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
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "tests/support/dem_config.hpp"
#include "tests/support/notify_socket.hpp"
#include "tests/support/process.hpp"
#include "tests/support/yaml_edit.hpp"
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

// A setpoint sample whose measured screw speed is within `tolerance_rpm` of `omega_rpm`.
inline auto omega_measured_near(double omega_rpm, double tolerance_rpm = 1.0) {
  return [=](const json& s) { return std::abs(s["omega_measured_rpm"].get<double>() - omega_rpm) < tolerance_rpm; };
}

// The shipped config's edits for a User-Mode Linux guest: the drives in afsd-sim-drive on vcan0.
// The guest is one slow virtual CPU (every system call is a ptrace round trip) and can stall for
// hundreds of milliseconds on a busy host: a 100 Hz loop and SYNC, a plant that answers each frame
// as it comes and steps at least every 10 ms (kGuestPlantPeriodUs) and longer heartbeat timeouts (the daemon's of the
// drives, the drives' of the daemon) keep the guest's load and the test's verdicts apart.
inline constexpr double kGuestHeartbeatTimeoutMs = 1000.0;
inline constexpr double kGuestLoopPeriodMs = 10.0;
inline constexpr int kGuestPlantPeriodUs = 10000;
inline void set_guest_config(YAML::Node& config) {
  set_key(config, "can.interface", "vcan0");
  set_key(config, "canopen.heartbeat_consumer_timeout_ms", kGuestHeartbeatTimeoutMs);
  set_key(config, "control.loop_rate_hz", 1000.0 / kGuestLoopPeriodMs);
  set_key(config, "canopen.sync_period_us", 10000);
  set_key(config, "canopen.screw_consumer_timeout_ms", 1000);
  set_key(config, "canopen.traverse_consumer_timeout_ms", 1200);
}

inline void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// A private config directory, a daemon on it, and the tools pointed at it.
class Daemon : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    // mkdtemp, not the process ID: User-Mode Linux guests see the host's /tmp, and their process IDs
    // repeat from boot to boot, so two HIL runs at once (two checkouts, a loaded CI host) would
    // share one directory and overwrite each other's config (seen under bench/hil-busy.sh).
    std::string pattern = (fs::temp_directory_path() / ("afsd-daemon-" + name + "-XXXXXX")).string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr) << pattern;
    dir_ = pattern;
    const fs::path shipped = fs::path(AFSD_SOURCE_DIR) / "config";
    fs::copy(shipped / "powders", dir_ / "powders", fs::copy_options::recursive);
    fs::copy_file(shipped / "fastdds-profile.xml", dir_ / "fastdds-profile.xml");
    config_yaml_ = shipped_config_yaml();
    // A domain of its own per test process, so parallel tests do not hear each other.
    domain_ = 100 + static_cast<int>(::getpid() % 100);
    set("dds.domain_id", domain_);
    // Recordings and the event log in the test's directory, not the user's state directory.
    set("recorder.state_dir", state_dir().string());
    // No DEM thread by default: it would compete for the cores with the loop (and, in User-Mode
    // Linux, with the guest's heartbeats); tests/daemon/test_daemon_dem.cpp sets a reduced DEM case.
    set("dem", YAML::Load("{mode: off}"));
    if (kHil) {
      heartbeat_timeout_ms_ = kGuestHeartbeatTimeoutMs;
      loop_period_ms_ = kGuestLoopPeriodMs;
      // DDS discovery between two participants in the guest takes seconds when it is slow.
      command_timeout_s_ = 60;
      set_guest_config(config_yaml_);
    } else {
      set("simulation.control_socket", (dir_ / "sim.sock").string());
    }
  }
  void TearDown() override {
    if (daemon_) {
      daemon_->signal(SIGTERM);
      // The stop sequence takes seconds; a daemon that has not ended in two minutes hangs.
      daemon_->wait(std::chrono::seconds(120));
      if (daemon_->timed_out()) ADD_FAILURE() << "afsd-feederd had not ended 120 s after SIGTERM: killed";
    }
    if (HasFailure()) {
      std::cerr << "---- daemon log ----\n" << read_text(dir_ / "daemon.err") << "--------------------\n";
      for (const auto& a : of_topic(read_samples(dir_ / "monitor.jsonl"), "alarm")) std::cerr << a.dump() << "\n";
      keep_logs();
    }
    fs::remove_all(dir_);
  }

  // Sets `dotted_key` ("control.loop_rate_hz") of the config the next start() or write_config()
  // writes; a key the shipped file lacks is added (tests/support/yaml_edit.hpp).
  template <typename T>
  void set(const std::string& dotted_key, const T& value) {
    set_key(config_yaml_, dotted_key, value);
  }

  std::string config() const { return (dir_ / "afsd-feeder.yaml").string(); }
  fs::path state_dir() const { return dir_ / "state"; }
  // Writes the config as set() left it (start() does; a reload test does it again before SIGHUP).
  void write_config() const { write_yaml(config(), config_yaml_); }

  void start(const std::vector<std::string>& env = {}) {
    write_config();
    if (kHil) {
      // The plant in a process of its own on vcan0, as on the rig. Real drives have processors of
      // their own; in the guest's one virtual CPU the plant runs at SCHED_FIFO 70 (below the loop's
      // 80), so a tool starting up (afsd-cmd's DDS participant) cannot hold back its heartbeats.
      sim_drive_ = std::make_unique<BackgroundProcess>(
          std::vector<std::string>{"/usr/bin/chrt", "-f", "70", kBin + "/afsd-sim-drive", "--interface", "vcan0",
                                   "--config", config(), "--control", (dir_ / "sim.sock").string(), "--period-us",
                                   std::to_string(kGuestPlantPeriodUs)},
          (dir_ / "sim.out").string(), (dir_ / "sim.err").string());
      sleep_s(0.2);
    }
    start_daemon(env);
  }

  // The daemon alone (again, after it was killed): its log and its notifications start afresh.
  // Returns once it has sent READY=1 (drives enabled, loop running) on a notify socket of the
  // test's, as systemd would see it; ready_status_ keeps that message's STATUS= line.
  void start_daemon(std::vector<std::string> env = {}) {
    daemon_.reset();
    notify_ = std::make_unique<NotifySocket>();
    env.push_back("NOTIFY_SOCKET=" + notify_->address());
    daemon_ =
        std::make_unique<BackgroundProcess>(std::vector<std::string>{kBin + "/afsd-feederd", "--config", config()},
                                            (dir_ / "daemon.out").string(), (dir_ / "daemon.err").string(), env);
    const std::string ready = wait_for_ready(0);
    ASSERT_FALSE(ready.empty()) << "no READY=1 from afsd-feederd "
                                << (daemon_->running() ? "in time" : "before it exited") << "; its log:\n"
                                << read_text(dir_ / "daemon.err");
    ready_status_ = NotifySocket::status_of(ready);
  }

  // Writes the config as set() left it and sends SIGHUP; returns once the daemon has answered with
  // READY=1 (after RELOADING=1), whether it took the file or refused it.
  void reload() {
    write_config();
    const std::size_t before = notify_->messages().size();
    daemon_->signal(SIGHUP);
    ASSERT_FALSE(wait_for_ready(before).empty()) << "no READY=1 after SIGHUP; the daemon's log:\n"
                                                 << read_text(dir_ / "daemon.err");
  }

  // The first READY=1 from message `from` of notifications() on; "" when none came (in time, or
  // before the daemon exited).
  std::string wait_for_ready(std::size_t from) {
    return notify_->wait_for(
        from, [](const std::string& m) { return m.rfind("READY=1", 0) == 0; }, kReadyTimeoutS,
        [this] { return daemon_->running(); });
  }

  // Waits for a notification from message `from` on for which `wanted` holds, up to `timeout_s` or
  // until the daemon has exited; whether one came.
  bool wait_for_notification(std::size_t from, const std::function<bool(const std::string&)>& wanted,
                             double timeout_s) {
    return !notify_->wait_for(from, wanted, timeout_s, [this] { return daemon_->running(); }).empty();
  }

  // The daemon's sd_notify messages since its last start_daemon(), in order.
  std::vector<std::string> notifications() const { return notify_ ? notify_->messages() : std::vector<std::string>{}; }

  afsd::test::ProcessResult cmd(std::vector<std::string> args) {
    args.insert(args.begin(),
                {kBin + "/afsd-cmd", "--config", config(), "--timeout-s", std::to_string(command_timeout_s_)});
    // afsd-cmd waits at most --timeout-s for the daemon and again for its reply: one that runs far
    // longer hangs, and the test fails with its logs kept instead of at CTest's timeout.
    return run_process(args, std::chrono::seconds(2 * command_timeout_s_ + 60));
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
    EXPECT_EQ(monitor_->wait(std::chrono::seconds(120)), 0) << read_text(dir_ / "monitor.err");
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

  // Starts the daemon and the monitor, feeds at 40 rpm and 10 mm/s, and trips the traverse drive
  // with AL001 (EMCY 0x2310) once the screw turns at speed: a drive fault the loop must safe-stop on.
  void feed_then_trip_the_traverse() {
    start();
    start_monitor();
    ok({"enable"});
    ok({"set", "--omega-rpm", "40", "--u-mm-s", "10"});
    ASSERT_TRUE(wait_for_sample("setpoint", omega_measured_near(40.0), 20.0)) << "the screw never reached 40 rpm";
    sim("alarm 2 0x2310");
  }

  // Booting two drives over SDO in User-Mode Linux takes seconds; an upper bound, not a wait.
  static constexpr double kReadyTimeoutS = 120.0;

  // A failed test's logs (daemon, monitor, simulated drives) outlive its directory, beside the
  // CAN trace scripts/uml-run.sh keeps: hil-logs/<test>/ under the working directory.
  void keep_logs() const {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path kept = fs::current_path() / "hil-logs" / (std::string(info->test_suite_name()) + "." + info->name());
    std::error_code ignored;
    fs::create_directories(kept, ignored);
    for (const char* name : {"daemon.err", "monitor.jsonl", "monitor.err", "sim.err", "afsd-feeder.yaml"}) {
      fs::copy_file(dir_ / name, kept / name, fs::copy_options::overwrite_existing, ignored);
    }
    std::cerr << "logs of the failed test kept in " << kept.string() << "\n";
  }

  fs::path dir_;
  YAML::Node config_yaml_;  // the config start() writes: the shipped one with the test's set()s
  int domain_ = 0;
  std::size_t monitor_read_bytes_ = 0;  // of monitor.jsonl, parsed into monitor_samples_
  std::vector<json> monitor_samples_;
  double heartbeat_timeout_ms_ = 250.0;  // canopen.heartbeat_consumer_timeout_ms of the test config
  double loop_period_ms_ = 2.0;          // 1 / control.loop_rate_hz
  int command_timeout_s_ = 10;           // afsd-cmd --timeout-s: discovery and the reply
  std::unique_ptr<BackgroundProcess> sim_drive_;
  std::unique_ptr<NotifySocket> notify_;  // the daemon's NOTIFY_SOCKET, fresh for each start_daemon()
  std::string ready_status_;              // STATUS= of the daemon's READY=1
  std::unique_ptr<BackgroundProcess> daemon_;
  std::unique_ptr<BackgroundProcess> monitor_;
};

}  // namespace afsd::test
