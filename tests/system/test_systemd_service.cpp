// afsd-feederd as the installed service under a real systemd: each test boots User-Mode Linux with
// systemd as PID 1 (scripts/uml-run.sh --systemd, scripts/uml-systemd-init.sh) on an overlay holding
// the package, or the build's `cmake --install`, and runs in the guest as a unit of its own. The
// daemon runs from its shipped unit (Type=notify, WatchdogSec, User=afsd, ProtectSystem=strict,
// CacheDirectory, LimitRTPRIO) on the installed config with can.interface: vcan0; the simulated
// drives run as a unit of the test's, afsd-sim-drive.service. docs/install.md describes it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sched.h>
#include <sys/ptrace.h>
#include <sys/wait.h>

#include <cstdlib>
#include <optional>

#include "daemon/alarm_codes.hpp"
#include "tests/support/daemon_fixture.hpp"

namespace afsd::test {
namespace {

namespace alarm_code = afsd::daemon::alarm_code;

ProcessResult sh(const std::string& command) { return run_process({"/bin/sh", "-c", command}); }

std::string env_or_fail(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr) throw std::runtime_error(std::string(name) + " unset: run under scripts/uml-run.sh --systemd");
  return value;
}

// One frame of `candump -L`: "(1700000000.123456) vcan0 201#0F00580200000000".
struct Frame {
  unsigned id = 0;
  std::vector<std::uint8_t> data;
};

std::vector<Frame> read_candump(const fs::path& file) {
  std::vector<Frame> frames;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    const auto hash = line.find('#');
    const auto space = line.rfind(' ', hash);
    if (hash == std::string::npos || space == std::string::npos) continue;
    Frame f;
    f.id = static_cast<unsigned>(std::stoul(line.substr(space + 1, hash - space - 1), nullptr, 16));
    for (std::size_t i = hash + 1; i + 1 < line.size(); i += 2) {
      f.data.push_back(static_cast<std::uint8_t>(std::stoul(line.substr(i, 2), nullptr, 16)));
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

// RPDO1 (0x200 + node): controlword, target velocity; TPDO1 (0x180 + node): statusword, velocity
// actual (drivers/asda_a2/asda_a2.cpp), little-endian.
std::int32_t velocity_of(const Frame& f) {
  if (f.data.size() < 6) return 0;
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[2]) | static_cast<std::uint32_t>(f.data[3]) << 8 |
                                   static_cast<std::uint32_t>(f.data[4]) << 16 |
                                   static_cast<std::uint32_t>(f.data[5]) << 24);
}
std::uint16_t controlword_of(const Frame& f) {
  return f.data.size() < 2 ? 0 : static_cast<std::uint16_t>(f.data[0] | f.data[1] << 8);
}

class SystemdService : public ::testing::Test {
 protected:
  void SetUp() override {
    unit_dir_ = env_or_fail("AFSD_GUEST_UNIT_DIR");
    // What the package (or cmake --install) put in the guest: the programs and the config the
    // shipped unit names.
    std::ifstream installed(env_or_fail("AFSD_GUEST_INSTALLED_FILES"));
    for (std::string line; std::getline(installed, line);) {
      const fs::path p(line);
      if (p.filename() == "afsd-feederd" && p.parent_path().filename() == "bin") bin_ = p.parent_path();
      if (p.filename() == "afsd-feeder.yaml") config_ = p;
    }
    ASSERT_FALSE(bin_.empty());
    ASSERT_FALSE(config_.empty());
    ASSERT_NE(read_text(unit_dir_ / "afsd-feederd.service").find("--config " + config_.string()), std::string::npos);
    config_yaml_ = YAML::LoadFile(config_.string());
    set_guest_config(config_yaml_);
    // Slow drives, so a stop in sequence spans many SYNC cycles.
    set_key(config_yaml_, "simulation.acceleration_limit_rpm_s", 300.0);
    set_key(config_yaml_, "dem", YAML::Load("{mode: off}"));
  }

  void TearDown() override {
    if (HasFailure()) {
      std::cerr << "---- journalctl -u afsd-feederd ----\n"
                << sh("journalctl --no-pager -u afsd-feederd -u afsd-sim-drive").out << "----\n";
    }
  }

  void write_config() { write_yaml(config_, config_yaml_); }

  // The simulated drives as a unit of their own, at SCHED_FIFO 70 like the daemon HIL tests' plant
  // (docs/hil.md), and the daemon on its shipped unit.
  void start_sim_drives() {
    write_config();
    std::ofstream(unit_dir_ / "afsd-sim-drive.service")
        << "[Unit]\nDescription=Simulated ASD-A2 drives on vcan0 (tests/system)\n"
        << "[Service]\nExecStart=" << (bin_ / "afsd-sim-drive").string() << " --interface vcan0 --config "
        << config_.string() << " --period-us " << kGuestPlantPeriodUs << "\n"
        << "CPUSchedulingPolicy=fifo\nCPUSchedulingPriority=70\n";
    ASSERT_EQ(sh("systemctl daemon-reload").exit_code, 0);
    const auto r = sh("systemctl start afsd-sim-drive");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  void start_daemon() {
    const auto r = sh("systemctl start afsd-feederd");
    ASSERT_EQ(r.exit_code, 0) << r.err << sh("systemctl status --no-pager afsd-feederd").out;
  }

  std::string property(const std::string& name) {
    std::string value = sh("systemctl show --value -p " + name + " afsd-feederd").out;
    while (!value.empty() && value.back() == '\n') value.pop_back();
    return value;
  }

  // The daemon's journal so far (journald writes out what it holds first).
  std::string journal(const std::string& options = "") {
    sh("journalctl --sync");
    return sh("journalctl --no-pager -o cat -u afsd-feederd " + options).out;
  }

  // Polls until `done` holds, up to `timeout_s`: the guest stalls for seconds on a busy host.
  static bool wait_until(const std::function<bool()>& done, double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < until) {
      if (done()) return true;
      sleep_s(0.25);
    }
    return done();
  }

  bool journal_has(const std::string& text, double timeout_s) {
    return wait_until([&] { return journal().find(text) != std::string::npos; }, timeout_s);
  }

  // afsd-cmd as the service's user, as an operator's session would be (its DDS shared memory then
  // matches the daemon's).
  ProcessResult cmd(const std::string& args) {
    return sh("setpriv --reuid=afsd --regid=afsd --clear-groups " + (bin_ / "afsd-cmd").string() + " --config " +
              config_.string() + " --timeout-s 60 " + args);
  }

  // Enables the drives; again while the daemon refuses because a guest stall let the heartbeats
  // lapse (the drives then quick-stop and come back, docs/hil.md). Any other refusal fails at once.
  void enable() {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    for (;;) {
      const auto r = cmd("enable");
      if (r.exit_code == 0) return;
      ASSERT_TRUE(r.err.find("is still present") != std::string::npos ||
                  r.err.find("not ready yet") != std::string::npos)
          << "enable: " << r.err << r.out;
      ASSERT_LT(std::chrono::steady_clock::now(), until) << "enable still refused: " << r.err;
      sleep_s(0.5);
    }
  }

  pid_t main_pid() { return static_cast<pid_t>(std::stol(property("MainPID"))); }

  // The thread of the daemon named `name` (pthread_setname_np), or nullopt.
  static std::optional<pid_t> thread_named(pid_t pid, const std::string& name) {
    for (const auto& task : fs::directory_iterator(fs::path("/proc") / std::to_string(pid) / "task")) {
      std::string comm = read_text(task.path() / "comm");
      if (!comm.empty() && comm.back() == '\n') comm.pop_back();
      if (comm == name) return static_cast<pid_t>(std::stol(task.path().filename().string()));
    }
    return std::nullopt;
  }

  fs::path unit_dir_;
  fs::path bin_;
  fs::path config_;
  YAML::Node config_yaml_;  // the installed config with the guest's and the test's edits
};

TEST_F(SystemdService, StartWaitsForReadyThenStatusReloadAndStopInSequence) {
  start_sim_drives();
  start_daemon();
  // Type=notify: active only once READY=1 came, which the daemon sends with the drives enabled; its
  // STATUS= line is the one READY=1 carried.
  EXPECT_EQ(property("ActiveState"), "active");
  EXPECT_EQ(property("StatusText").rfind("idle, powder A", 0), 0u) << property("StatusText");
  EXPECT_NE(journal().find("drives in Operation Enabled"), std::string::npos) << journal();
  const std::string status = sh("systemctl status --no-pager afsd-feederd").out;
  EXPECT_NE(status.find("Status: \"idle, powder A"), std::string::npos) << status;
  EXPECT_NE(status.find("active (running)"), std::string::npos) << status;

  // systemctl reload: SIGHUP, the new file in use as parameters version 2.
  set_key(config_yaml_, "control.jam_margin_fraction", 0.3);
  write_config();
  const auto reload = sh("systemctl reload afsd-feederd");
  ASSERT_EQ(reload.exit_code, 0) << reload.err;
  EXPECT_TRUE(journal_has("as parameters version 2", 60.0)) << journal();

  // Feeding, with the bus recorded from here on.
  const fs::path trace = fs::temp_directory_path() / "afsd-stop-sequence.candump";
  BackgroundProcess candump({"/usr/bin/candump", "-L", "vcan0"}, trace.string(), "/dev/null");
  // 0x181: the screw's velocity actual, 0.1 rpm units: running at 60 rpm. A guest stall that lets the
  // heartbeats lapse stops the drives (safe stop); the operator then enables again.
  const auto screw_at_60_rpm = [&] {
    const auto frames = read_candump(trace);
    return std::any_of(frames.begin(), frames.end(),
                       [](const Frame& f) { return f.id == 0x181 && velocity_of(f) >= 590; });
  };
  for (int attempt = 0; attempt < 3 && !screw_at_60_rpm(); ++attempt) {
    ASSERT_NO_FATAL_FAILURE(enable());
    const auto set = cmd("set --omega-rpm 60 --u-mm-s 20");
    ASSERT_EQ(set.exit_code, 0) << set.err << set.out;
    wait_until(screw_at_60_rpm, 30.0);
  }
  ASSERT_TRUE(screw_at_60_rpm()) << "the screw never reached 60 rpm";

  const auto stop = sh("systemctl stop afsd-feederd");
  ASSERT_EQ(stop.exit_code, 0) << stop.err;
  EXPECT_EQ(property("ActiveState"), "inactive");
  EXPECT_EQ(property("Result"), "success");  // exit 0 within TimeoutStopSec, no SIGKILL
  EXPECT_NE(journal().find("stopped: drives disabled"), std::string::npos) << journal();
  candump.signal(SIGTERM);
  candump.wait();

  // On the bus: the screw's target to zero first; the traverse's only once the screw reports it has
  // stopped; then both drives leave Operation Enabled (controlword no longer 0x000F).
  const auto frames = read_candump(trace);
  std::ptrdiff_t last_screw_running = -1;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].id == 0x201 && velocity_of(frames[i]) != 0) last_screw_running = static_cast<std::ptrdiff_t>(i);
  }
  ASSERT_GE(last_screw_running, 0);
  std::ptrdiff_t screw_zero = -1, screw_stopped = -1, traverse_zero = -1, screw_off = -1, traverse_off = -1;
  for (auto i = last_screw_running + 1; i < static_cast<std::ptrdiff_t>(frames.size()); ++i) {
    const Frame& f = frames[static_cast<std::size_t>(i)];
    if (screw_zero < 0 && f.id == 0x201 && velocity_of(f) == 0) screw_zero = i;
    if (screw_zero >= 0 && screw_stopped < 0 && f.id == 0x181 && std::abs(velocity_of(f)) <= 5) screw_stopped = i;
    if (traverse_zero < 0 && f.id == 0x202 && velocity_of(f) == 0) traverse_zero = i;
    if (screw_off < 0 && f.id == 0x201 && (controlword_of(f) & 0x000F) != 0x000F) screw_off = i;
    if (traverse_off < 0 && f.id == 0x202 && (controlword_of(f) & 0x000F) != 0x000F) traverse_off = i;
  }
  ASSERT_GE(screw_zero, 0);
  ASSERT_GE(screw_stopped, 0);
  ASSERT_GE(traverse_zero, 0);
  EXPECT_LT(screw_zero, traverse_zero);
  EXPECT_LT(screw_stopped, traverse_zero) << "the traverse stopped before the screw had";
  ASSERT_GE(screw_off, 0);
  ASSERT_GE(traverse_off, 0);
  EXPECT_GT(screw_off, traverse_zero);
  EXPECT_GT(traverse_off, traverse_zero);
}

// The journal holds the alarms at their priorities, with their fields; -p warning lists them, and
// not the info lines.
TEST_F(SystemdService, AlarmsReachTheJournalAtTheirPriorityWithTheirFields) {
  start_sim_drives();
  start_daemon();
  ASSERT_NO_FATAL_FAILURE(enable());
  // A command outside its range: a warning alarm from the command check (no drive: no NODE_ID).
  const auto rejected = cmd("set --omega-rpm 500");
  EXPECT_NE(rejected.exit_code, 0);
  // The drives gone: the screw's heartbeat is lost, a critical alarm of node 1.
  ASSERT_EQ(sh("systemctl kill --signal=SIGKILL afsd-sim-drive").exit_code, 0);
  char heartbeat_lost[16];
  std::snprintf(heartbeat_lost, sizeof heartbeat_lost, "0x%04X", alarm_code::kHeartbeatLost);
  char command_rejected[16];
  std::snprintf(command_rejected, sizeof command_rejected, "0x%04X", alarm_code::kCommandRejected);
  ASSERT_TRUE(journal_has(std::string("alarm ") + heartbeat_lost + " [screw]", 60.0)) << journal();

  const std::string warnings = journal("-p warning");
  EXPECT_NE(warnings.find(std::string("alarm ") + command_rejected + " [command]"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find(std::string("alarm ") + heartbeat_lost + " [screw]"), std::string::npos) << warnings;
  EXPECT_EQ(warnings.find("ready:"), std::string::npos) << "an info line at -p warning:\n" << warnings;
  const std::string errors = journal("-p err");
  EXPECT_EQ(errors.find(std::string("alarm ") + command_rejected), std::string::npos) << errors;
  EXPECT_NE(errors.find(std::string("alarm ") + heartbeat_lost + " [screw]"), std::string::npos) << errors;
  EXPECT_NE(journal("-p info").find("ready:"), std::string::npos);

  sh("journalctl --sync");
  const auto fields = sh(std::string("journalctl --no-pager -o json -u afsd-feederd ALARM_CODE=") + heartbeat_lost +
                         " ALARM_SOURCE=screw");
  std::istringstream lines(fields.out);
  std::string first;
  ASSERT_TRUE(std::getline(lines, first)) << fields.err;
  const auto entry = nlohmann::json::parse(first);
  EXPECT_EQ(entry["NODE_ID"], "1");
  EXPECT_EQ(entry["SEVERITY"], "critical");
  EXPECT_EQ(entry["PRIORITY"], "3");  // LOG_ERR
  EXPECT_EQ(entry["SYSLOG_IDENTIFIER"], "afsd-feederd");
  const auto command_fields =
      sh(std::string("journalctl --no-pager -o json -u afsd-feederd ALARM_CODE=") + command_rejected);
  std::istringstream command_lines(command_fields.out);
  ASSERT_TRUE(std::getline(command_lines, first)) << command_fields.err;
  const auto command_entry = nlohmann::json::parse(first);
  EXPECT_EQ(command_entry["SEVERITY"], "warning");
  EXPECT_EQ(command_entry["PRIORITY"], "4");  // LOG_WARNING
  EXPECT_FALSE(command_entry.contains("NODE_ID"));
}

// The loop thread stopped by a tracer (PTRACE_INTERRUPT stops that one thread, not the process):
// the supervisor sees the loop's heartbeat stand still and stops the WATCHDOG=1 pings, systemd kills
// the daemon after WatchdogSec and starts it again (Restart=on-failure), and the new one comes up.
TEST_F(SystemdService, StalledLoopStopsTheWatchdogPingsAndSystemdRestartsTheDaemon) {
  start_sim_drives();
  start_daemon();
  const pid_t first = main_pid();
  const auto loop = thread_named(first, "afsd-loop");
  ASSERT_TRUE(loop.has_value());
  const pid_t tracer = fork();
  ASSERT_GE(tracer, 0);
  if (tracer == 0) {
    if (ptrace(PTRACE_SEIZE, *loop, nullptr, nullptr) != 0) _exit(10);
    if (ptrace(PTRACE_INTERRUPT, *loop, nullptr, nullptr) != 0) _exit(11);
    int status = 0;
    waitpid(*loop, &status, __WALL);  // the loop thread in its stop
    pause();                          // holds it there until the test kills the tracer
    _exit(0);
  }
  const bool restarted = wait_until(
      [&] { return property("NRestarts") == "1" && property("ActiveState") == "active" && main_pid() != first; },
      120.0);
  kill(tracer, SIGKILL);
  waitpid(tracer, nullptr, 0);
  ASSERT_TRUE(restarted) << sh("systemctl status --no-pager afsd-feederd").out;
  sh("journalctl --sync");
  const std::string manager = sh("journalctl --no-pager -o cat _PID=1").out;
  EXPECT_NE(manager.find("afsd-feederd.service: Watchdog timeout"), std::string::npos) << manager;
  EXPECT_EQ(property("StatusText").rfind("idle, powder A", 0), 0u) << property("StatusText");
}

// The sandbox of the shipped unit still gives the daemon what it needs: SCHED_FIFO for the loop
// (LimitRTPRIO), the afsd user, and for the DEM thread its cache ($CACHE_DIRECTORY from
// CacheDirectory=, writable under ProtectSystem=strict), where it finds the settled bed.
TEST_F(SystemdService, SandboxGivesTheLoopFifoAndTheDemThreadItsCache) {
  YAML::Node dem = reduced_dem_section("thread", "");
  dem.remove("cache_dir");  // the daemon takes $CACHE_DIRECTORY
  // One result is all this test needs: a point of 0.006 s (the reduced case's 0.03 s took minutes
  // in the guest, most of this test's time in CI).
  dem["duration_s"] = "0.006";
  dem["transient_s"] = "0.002";
  set_key(config_yaml_, "dem", dem);
  // The reduced case's settled bed (the dem_settled_bed fixture's), where the unit's cache will be.
  fs::create_directories("/var/cache/afsd-feeder");
  fs::copy(dem_test_cache_dir(), "/var/cache/afsd-feeder",
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  start_sim_drives();
  start_daemon();
  const pid_t started = main_pid();
  const std::string proc_status = read_text(fs::path("/proc") / std::to_string(started) / "status");
  const std::string afsd_uid = sh("id -u afsd").out;
  EXPECT_NE(proc_status.find("Uid:\t" + afsd_uid.substr(0, afsd_uid.size() - 1) + "\t"), std::string::npos)
      << proc_status;
  const auto loop = thread_named(started, "afsd-loop");
  ASSERT_TRUE(loop.has_value());
  EXPECT_EQ(sched_getscheduler(*loop), SCHED_FIFO);
  sched_param param{};
  ASSERT_EQ(sched_getparam(*loop, &param), 0);
  EXPECT_EQ(param.sched_priority, 80);  // control.rt_priority
  EXPECT_EQ(journal().find("SCHED_FIFO priority 80 refused"), std::string::npos) << journal();
  EXPECT_TRUE(thread_named(started, "afsd-dem").has_value());

  // The DEM thread runs the point from the bed in its cache: a result, no settling, no failure. The
  // point is due once the loop has held it a while; a guest stall that stops the drives (or lets
  // the watchdog restart the daemon) ends the feeding, and the operator starts it again.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(600);
  while (journal().find("dem: case ") == std::string::npos && std::chrono::steady_clock::now() < until) {
    ASSERT_NO_FATAL_FAILURE(enable());
    ASSERT_EQ(cmd("set --omega-rpm 30 --u-mm-s 10").exit_code, 0);
    const std::string pid_now = property("MainPID");
    const auto safe_stops = [&] {
      const std::string log = journal();
      std::size_t n = 0;
      for (auto at = log.find("safe stop"); at != std::string::npos; at = log.find("safe stop", at + 1)) ++n;
      return n;
    };
    const std::size_t safe_stops_before = safe_stops();
    wait_until(
        [&] {
          return journal().find("dem: case ") != std::string::npos || property("MainPID") != pid_now ||
                 safe_stops() > safe_stops_before;
        },
        120.0);
  }
  ASSERT_NE(journal().find("dem: case "), std::string::npos) << journal();
  const pid_t pid = main_pid();
  const std::string log = journal();
  EXPECT_EQ(log.find("no settled bed"), std::string::npos) << log;
  EXPECT_EQ(log.find("the DEM thread stops"), std::string::npos) << log;
  const std::string environ = read_text(fs::path("/proc") / std::to_string(pid) / "environ");
  EXPECT_NE(environ.find("CACHE_DIRECTORY=/var/cache/afsd-feeder"), std::string::npos);
  // In the daemon's mount namespace the cache is writable while the system is not (ProtectSystem=strict).
  EXPECT_EQ(sh("stat -c %U /var/cache/afsd-feeder").out, "afsd\n");
  const std::string in_daemon_namespace = "nsenter -t " + std::to_string(pid) + " -m ";
  const auto cache_write = sh(in_daemon_namespace + "touch /var/cache/afsd-feeder/.written");
  EXPECT_EQ(cache_write.exit_code, 0) << cache_write.err;
  const auto system_write = sh(in_daemon_namespace + "touch /usr/.written");
  EXPECT_NE(system_write.exit_code, 0);
  EXPECT_NE(system_write.err.find("Read-only file system"), std::string::npos) << system_write.err;
}

}  // namespace
}  // namespace afsd::test
