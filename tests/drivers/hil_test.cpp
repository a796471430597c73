// Hardware-in-the-loop: the master on real SocketCAN (vcan0) against afsd-sim-drive running as a
// separate process. Runs inside User-Mode Linux via scripts/uml-run.sh (CTest label hil), one test
// per boot. The loop runs in real time at the configured SYNC period; the only time limits that
// decide a test are the protocol timeouts it checks (heartbeat, SDO); the others only bound a hang.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>

#include "config/feeder_config.hpp"
#include "drivers/can/can_link.hpp"
#include "drivers/can/socketcan_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "drivers/from_config.hpp"
#include "recording_drive.hpp"
#include "tests/support/vcan.hpp"

extern char** environ;

using namespace afsd;
using namespace std::chrono_literals;
using test::RecordingDrive;

namespace {

const std::string kConfig = std::string(AFSD_SOURCE_DIR) + "/config/afsd-feeder.yaml";

class Hil : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = config::load_feeder_config(kConfig);
    // The drives consume this master's heartbeat, sent from cycle(): a stalled guest must not make
    // them quick-stop in the middle of a test about something else.
    config_.canopen.screw_consumer_timeout_ms = 1000;
    config_.canopen.traverse_consumer_timeout_ms = 1200;
    // Every system call in the guest is a ptrace round trip (tens of microseconds): a simulated
    // drive's SDO answer can take longer than the rig's 100 ms.
    config_.canopen.sdo_timeout_ms = 500;
    // mkdtemp, not the process ID: User-Mode Linux guests see the host's /tmp, and every guest gives
    // its test the same few process IDs.
    std::string dir = (std::filesystem::temp_directory_path() / "afsd-hil-XXXXXX").string();
    ASSERT_NE(::mkdtemp(dir.data()), nullptr) << dir;
    socket_dir_ = dir;
    control_path_ = dir + "/sim-drive.sock";
    const std::string sim = std::string(AFSD_BIN_DIR) + "/afsd-sim-drive";
    std::vector<std::string> args = {sim,          "--interface", "vcan0", "--node",    "1:screw",    "--node",
                                     "2:traverse", "--config",    kConfig, "--control", control_path_};
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ASSERT_EQ(::posix_spawn(&sim_pid_, sim.c_str(), nullptr, nullptr, argv.data(), environ), 0);
    // Wait for the simulator's control socket, or for the simulator to end: no fixed bound, since a
    // stalled guest can outlast any (a hang is CTest's timeout).
    while (!std::filesystem::exists(control_path_)) {
      int status = 0;
      if (::waitpid(sim_pid_, &status, WNOHANG) == sim_pid_) {
        sim_pid_ = -1;  // reaped: TearDown must not signal the pid
        FAIL() << "afsd-sim-drive ended before it opened " << control_path_ << " (wait status " << status << ")";
      }
      ::usleep(10000);
    }
    bus_ = std::make_unique<can::SocketCanBus>(drivers::socketcan_options(can_config()));
    master_ = std::make_unique<canopen::Master>(*bus_, drivers::master_config(config_));
    screw_ = std::make_unique<RecordingDrive>(1, drivers::screw_profile(config_));
    traverse_ = std::make_unique<RecordingDrive>(2, drivers::traverse_profile(config_));
    master_->add_driver(*screw_);
    master_->add_driver(*traverse_);
    clock_gettime(CLOCK_MONOTONIC, &next_);
  }
  void TearDown() override {
    if (sim_pid_ > 0) {
      ::kill(sim_pid_, SIGTERM);
      int status = 0;
      ::waitpid(sim_pid_, &status, 0);
    }
    if (!socket_dir_.empty()) {
      std::error_code ignored;
      std::filesystem::remove_all(socket_dir_, ignored);
    }
    // Print the statistics next to the candump trace the harness appends.
    if (master_) {
      const auto& s = master_->statistics();
      std::printf("master: %llu SYNCs, %llu missed, %llu RPDOs, %llu TPDOs, %llu SDO timeouts, %llu EMCYs\n",
                  static_cast<unsigned long long>(s.syncs_sent), static_cast<unsigned long long>(s.missed_syncs),
                  static_cast<unsigned long long>(s.rpdos_sent), static_cast<unsigned long long>(s.tpdos_received),
                  static_cast<unsigned long long>(s.sdo_timeouts), static_cast<unsigned long long>(s.emcy_received));
    }
  }
  config::FeederConfig can_config() const {
    config::FeederConfig c = config_;
    c.can.interface = "vcan0";
    return c;
  }

  // One loop cycle at the SYNC period, on an absolute schedule like the daemon's loop.
  void cycle() {
    next_.tv_nsec += static_cast<long>(std::chrono::nanoseconds(master_->config().sync_period).count());
    while (next_.tv_nsec >= 1'000'000'000L) {
      next_.tv_nsec -= 1'000'000'000L;
      ++next_.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr);
    previous_ = now_;
    now_ = canopen::Clock::now();
    master_->poll(now_);
    master_->sync_and_write(now_);
  }
  bool run_until(const std::function<bool()>& done, std::chrono::milliseconds guard) {
    const auto end = canopen::Clock::now() + guard;
    while (!done()) {
      if (canopen::Clock::now() > end) return false;
      cycle();
    }
    return true;
  }
  // Sends one fault command from a bound socket and waits for the simulated drives' "ok", which
  // they send once the command has taken effect: a stalled guest cannot let the test run ahead.
  void command(const std::string& text) {
    const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
    const std::string reply_path = control_path_ + ".reply";
    sockaddr_un self{};
    self.sun_family = AF_UNIX;
    std::strncpy(self.sun_path, reply_path.c_str(), sizeof(self.sun_path) - 1);
    ::unlink(reply_path.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&self), sizeof(self)), 0) << reply_path;
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, control_path_.c_str(), sizeof(addr.sun_path) - 1);
    const ssize_t n = ::sendto(fd, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    timeval timeout{30, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    char answer[256] = {};
    const ssize_t got = n == static_cast<ssize_t>(text.size()) ? ::recv(fd, answer, sizeof(answer) - 1, 0) : -1;
    ::close(fd);
    ::unlink(reply_path.c_str());
    ASSERT_EQ(n, static_cast<ssize_t>(text.size())) << text;
    ASSERT_GT(got, 0) << "no answer to '" << text << "' within 30 s";
    ASSERT_EQ(std::string(answer, static_cast<std::size_t>(got)), "ok") << text;
  }
  void boot() {
    master_->boot(canopen::Clock::now());
    // Bounded by the protocol: boot_timeout x (1 + boot_retries) plus the SDO timeouts of the script.
    ASSERT_TRUE(run_until([&] { return screw_->boot && traverse_->boot; }, 30s));
    ASSERT_TRUE(screw_->boot->ok()) << canopen::to_string(screw_->boot->status);
    ASSERT_TRUE(traverse_->boot->ok()) << canopen::to_string(traverse_->boot->status);
  }
  void enable_both() {
    boot();
    screw_->enable();
    traverse_->enable();
    ASSERT_TRUE(run_until(
        [&] {
          return screw_->state() == ds402::State::kOperationEnabled &&
                 traverse_->state() == ds402::State::kOperationEnabled;
        },
        5s));
  }
  const canopen::SdoResult& sdo(const std::function<bool()>& request, RecordingDrive& d) {
    const std::size_t before = d.sdo_results.size();
    EXPECT_TRUE(request());
    EXPECT_TRUE(run_until([&] { return d.sdo_results.size() > before; }, 10s));
    return d.sdo_results.back();
  }

  config::FeederConfig config_;
  std::string socket_dir_;  // the control socket and its reply socket
  std::string control_path_;
  pid_t sim_pid_ = -1;
  std::unique_ptr<can::SocketCanBus> bus_;
  std::unique_ptr<canopen::Master> master_;
  std::unique_ptr<RecordingDrive> screw_, traverse_;
  timespec next_{};
  canopen::TimePoint now_{}, previous_{};
};

}  // namespace

TEST_F(Hil, BootsAndConfiguresPdosOfTwoNodes) {
  boot();
  EXPECT_EQ(sdo([&] { return master_->sdo_upload(1, 0x1A01, 2); }, *screw_).value, 0x603F0010u);
  EXPECT_EQ(sdo([&] { return master_->sdo_upload(2, 0x1A00, 0); }, *traverse_).value, 2u);
  EXPECT_EQ(sdo([&] { return master_->sdo_upload(2, 0x6060, 0); }, *traverse_).value, 3u);
  const auto& name = sdo([&] { return master_->sdo_upload(1, 0x1008, 0); }, *screw_);
  ASSERT_TRUE(name.ok()) << canopen::sdo_abort_text(name.abort_code);
  EXPECT_EQ(screw_->sdo_data.back(), "ASDA-A2 (simulated screw)");
  // The TPDOs the boot mapped arrive with the next SYNCs.
  EXPECT_TRUE(run_until([&] { return screw_->feedback().updates > 0 && traverse_->feedback().updates > 0; }, 10s));
}

TEST_F(Hil, ReachesOperationEnabledAndTracksVelocity) {
  enable_both();
  EXPECT_EQ(screw_->feedback().mode_display, ds402::kProfileVelocityMode);
  traverse_->set_target_speed_mm_s(10.0);  // U before omega, as the daemon sequences it
  ASSERT_TRUE(run_until([&] { return std::abs(traverse_->actual_speed_mm_s() - 10.0) < 0.01; }, 5s));
  screw_->set_target_output_rpm(40.0);
  ASSERT_TRUE(run_until(
      [&] {
        return (screw_->feedback().statusword & ds402::statusword::kTargetReached) &&
               std::abs(screw_->actual_output_rpm() - 40.0) < 0.1;
      },
      5s));
  // Torque comes in TPDO2, which may land one poll after TPDO1 on a real bus: wait for it.
  EXPECT_TRUE(run_until([&] { return screw_->actual_torque_percent() > 5.0; }, 5s))
      << screw_->actual_torque_percent() << " %";
  screw_->set_target_output_rpm(20.0);
  ASSERT_TRUE(run_until([&] { return std::abs(screw_->actual_output_rpm() - 20.0) < 0.1; }, 5s));
  EXPECT_EQ(screw_->state(), ds402::State::kOperationEnabled);
}

TEST_F(Hil, LostHeartbeatDetectedWithinTimeoutPlusOnePeriod) {
  boot();
  // The boot ends on the traverse's first heartbeat in operational: wait for a regular one after it,
  // so the timeout runs from a heartbeat of the steady state.
  const auto boot_heartbeat = master_->last_heartbeat(2);
  ASSERT_TRUE(run_until([&] { return master_->last_heartbeat(2) > boot_heartbeat; }, 10s));
  command("heartbeat 2 off");
  ASSERT_TRUE(run_until([&] { return traverse_->lost_at.has_value(); }, 10s));
  const auto latency = *traverse_->lost_at - *traverse_->lost_last_seen;
  const auto timeout = master_->config().heartbeat_consumer_timeout;
  // Detection happens in the first poll after the timeout, so within the timeout plus the cycle
  // that poll closed (measured, as a real-time loop's cycle can stretch).
  const auto cycle = *traverse_->lost_at - previous_;
  EXPECT_GT(latency, timeout);
  EXPECT_LE(latency, timeout + cycle) << "cycle " << std::chrono::duration<double, std::milli>(cycle).count() << " ms";
  // (Whether the screw's heartbeat also stayed in time depends on this machine's scheduling, so it
  // is asserted in the simulated-time integration test, not here.)
  command("heartbeat 2 on");
  ASSERT_TRUE(run_until([&] { return traverse_->regained_at.has_value(); }, 10s));
}

TEST_F(Hil, EmcyDecodedToDeltaAlarmName) {
  enable_both();
  command("alarm 1 0x3230");
  ASSERT_TRUE(run_until([&] { return !screw_->emcys.empty(); }, 10s));
  const auto& e = screw_->emcys.front().emcy;
  EXPECT_EQ(e.code, 0x3230);
  const asda_a2::Alarm* alarm = asda_a2::find_alarm(e.code);
  ASSERT_NE(alarm, nullptr);
  EXPECT_STREQ(alarm->id, "AL006");
  EXPECT_STREQ(alarm->name, "overload");
  EXPECT_TRUE(alarm->jam_signature);
  // The statusword comes in TPDO1, 0x603F in TPDO2, each on its own: wait for both.
  EXPECT_TRUE(
      run_until([&] { return screw_->state() == ds402::State::kFault && screw_->feedback().error_code == 0x3230; }, 5s))
      << ds402::to_string(screw_->state()) << ", error code 0x" << std::hex << screw_->feedback().error_code;
}

TEST_F(Hil, SdoTimeoutAndAbortHandling) {
  boot();
  command("sdo 1 off");
  const auto& r = sdo([&] { return master_->sdo_upload(1, 0x6041, 0); }, *screw_);
  EXPECT_EQ(r.abort_code, canopen::sdo_abort::kTimeout) << canopen::sdo_abort_text(r.abort_code);
  EXPECT_EQ(r.attempts, 1 + master_->config().sdo_retries);
  command("sdo 1 on");  // answered once the drive serves SDOs again
  const auto& missing = sdo([&] { return master_->sdo_upload(1, 0x3000, 0); }, *screw_);
  EXPECT_EQ(missing.abort_code, canopen::sdo_abort::kNoObject);
  EXPECT_STREQ(canopen::sdo_abort_text(missing.abort_code), "object does not exist in the object dictionary");
  EXPECT_EQ(sdo([&] { return master_->sdo_download(1, 0x6041, 0, 1, 2); }, *screw_).abort_code,
            canopen::sdo_abort::kReadOnly);
  EXPECT_TRUE(sdo([&] { return master_->sdo_upload(1, 0x6041, 0); }, *screw_).ok());
}

TEST_F(Hil, RecoveryAfterFaultReset) {
  enable_both();
  command("alarm 2 0x8611");
  // The fault state (TPDO1) and the alarm's code (0x603F, TPDO2) arrive each on its own.
  ASSERT_TRUE(
      run_until([&] { return traverse_->state() == ds402::State::kFault && traverse_->alarm() != nullptr; }, 10s))
      << ds402::to_string(traverse_->state());
  EXPECT_STREQ(traverse_->alarm()->id, "AL009");
  traverse_->fault_reset();
  EXPECT_TRUE(run_until(
      [&] { return traverse_->state() == ds402::State::kOperationEnabled && traverse_->feedback().error_code == 0; },
      5s))
      << ds402::to_string(traverse_->state()) << ", error code 0x" << std::hex << traverse_->feedback().error_code;
  traverse_->set_target_speed_mm_s(5.0);
  ASSERT_TRUE(run_until([&] { return std::abs(traverse_->actual_speed_mm_s() - 5.0) < 0.01; }, 5s));
}

TEST_F(Hil, InterfaceDownIsReportedAndRecovered) {
  boot();
  ASSERT_EQ(std::system("ip link set vcan0 down"), 0);
  ASSERT_TRUE(run_until([&] { return master_->bus_state() == can::BusState::kDown; }, 5s));
  ASSERT_EQ(std::system("ip link set vcan0 up"), 0);
  ASSERT_TRUE(run_until([&] { return master_->bus_state() == can::BusState::kErrorActive; }, 5s));
  ASSERT_GE(screw_->bus_states.size(), 2u);
  EXPECT_EQ(screw_->bus_states.front().second, can::BusState::kDown);
  EXPECT_EQ(screw_->bus_states.back().second, can::BusState::kErrorActive);
  EXPECT_EQ(bus_->statistics().recoveries, 1u);
}

using afsd::test::inject_error_frame;

TEST_F(Hil, ErrorFramesDriveBusStatesAndBusOffRecovers) {
  boot();
  inject_error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING);
  ASSERT_TRUE(run_until([&] { return master_->bus_state() == can::BusState::kErrorWarning; }, 5s));
  inject_error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  ASSERT_TRUE(run_until([&] { return master_->bus_state() == can::BusState::kErrorPassive; }, 5s));
  inject_error_frame(CAN_ERR_BUSOFF, 0);
  ASSERT_TRUE(run_until([&] { return master_->bus_state() == can::BusState::kBusOff; }, 5s));
  const auto failures = master_->statistics().send_failures;
  // Nothing goes out while bus-off: the next SYNC fails to send.
  EXPECT_TRUE(run_until([&] { return master_->statistics().send_failures > failures; }, 5s));
  inject_error_frame(CAN_ERR_RESTARTED, 0);  // the kernel's message after restart-ms / ip link restart
  ASSERT_TRUE(run_until([&] { return master_->bus_state() == can::BusState::kErrorActive; }, 5s));
  EXPECT_EQ(bus_->statistics().recoveries, 1u);
  EXPECT_EQ(bus_->statistics().bus_off_events, 1u);
  std::vector<can::BusState> seen;
  for (const auto& change : screw_->bus_states) seen.push_back(change.second);
  EXPECT_EQ(seen, (std::vector<can::BusState>{can::BusState::kErrorWarning, can::BusState::kErrorPassive,
                                              can::BusState::kBusOff, can::BusState::kErrorActive}));
  // The conversation resumes: TPDOs arrive again.
  const auto updates = screw_->feedback().updates;
  ASSERT_TRUE(run_until([&] { return screw_->feedback().updates > updates + 10; }, 5s));
}

// rtnetlink on a real vcan: the kernel names its kind and gives no bit timing, so the daemon's
// bit-rate check has nothing to compare (docs/configuration.md, can.bitrate_kbit_s).
TEST(HilSocketCan, VcanLinkHasAKindAndNoBitTiming) {
  const can::CanLink link = can::read_can_link("vcan0");
  EXPECT_EQ(link.kind, "vcan");
  EXPECT_FALSE(link.bitrate_bit_s.has_value());
  EXPECT_EQ(can::bitrate_mismatch(link, "vcan0", 1000), "");
}

TEST(HilSocketCan, ClearErrorsForMissingAndDownInterfaces) {
  try {
    can::SocketCanBus bus({"vcan7"});
    ADD_FAILURE() << "opened a CAN interface that does not exist";
  } catch (const can::CanError& e) {
    EXPECT_NE(std::string(e.what()).find("no such CAN interface 'vcan7'"), std::string::npos) << e.what();
  }
  ASSERT_EQ(std::system("ip link set vcan0 down"), 0);
  try {
    can::SocketCanBus bus({"vcan0"});
    ADD_FAILURE() << "opened a CAN interface that is down";
  } catch (const can::CanError& e) {
    EXPECT_NE(std::string(e.what()).find("'vcan0' is down (ip link set up vcan0)"), std::string::npos) << e.what();
  }
  ASSERT_EQ(std::system("ip link set vcan0 up"), 0);
  can::SocketCanBus bus({"vcan0"});
  EXPECT_EQ(bus.state(), can::BusState::kErrorActive);
}
