// DDS Security as config/security/ and config/fastdds-profile-secure.xml.in ship it, with a PKI from
// make-dev-pki.sh: an operator identity steers the daemon, a monitor identity reads telemetry but
// may not send commands, and a participant without credentials sees nothing; from another host
// (a network namespace with an address of its own) too, which the host-only default profile refuses.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "daemon/dds/dds_bridge.hpp"
#include "dds_test_support.hpp"
#include "tests/support/netns.hpp"
#include "tests/support/process.hpp"

namespace afsd::dds {
namespace {

namespace fs = std::filesystem;
const std::string kBin = AFSD_BIN_DIR;

// A bridge on the daemon's identity that accepts every command and publishes a setpoint every 10 ms.
class SecureDaemon {
 public:
  explicit SecureDaemon(const config::DdsConfig& c) : bridge_(c), thread_([this] { serve(); }) {}
  ~SecureDaemon() {
    stop_ = true;
    thread_.join();
  }
  std::atomic<int> commands{0};

 private:
  void serve() {
    while (!stop_) {
      CommandSample command;
      while (bridge_.pop_command(command)) {
        ++commands;
        bridge_.push_reply(make_reply(command, true));
      }
      SetpointSample s;
      s.omega_asked_rpm = 100.0;
      bridge_.push_setpoint(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  DdsBridge bridge_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class SecureRig : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pki_ = new fs::path(fs::temp_directory_path() / ("afsd-pki-test-" + std::to_string(::getpid())));
    const test::ProcessResult r = test::run_process(
        {"/bin/sh", std::string(AFSD_SOURCE_DIR) + "/config/security/make-dev-pki.sh", pki_->string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*pki_);
    delete pki_;
  }
  static std::string profile(const std::string& identity) {
    return (*pki_ / ("profile-" + identity + ".xml")).string();
  }

  static fs::path* pki_;
};
fs::path* SecureRig::pki_ = nullptr;

TEST_F(SecureRig, OnlyPermittedIdentitiesSteerTheRig) {
  config::DdsConfig c;
  c.domain_id = 198;
  c.profile_file = profile("afsd-feederd");
  c.clean_shm_on_start = false;  // parallel test processes: see test_dds_bridge.cpp
  SecureDaemon daemon(c);

  const test::ProcessResult op = test::run_process({kBin + "/afsd-cmd", "--domain-id", "198", "--profile-file",
                                                    profile("afsd-operator"), "--timeout-s", "30", "enable"});
  EXPECT_EQ(op.exit_code, 0) << op.err;
  EXPECT_EQ(daemon.commands.load(), 1);

  // The monitor's permissions do not allow publishing on afsd/command: Fast DDS refuses the writer.
  const test::ProcessResult monitor_cmd = test::run_process({kBin + "/afsd-cmd", "--domain-id", "198", "--profile-file",
                                                             profile("afsd-monitor"), "--timeout-s", "3", "enable"});
  EXPECT_NE(monitor_cmd.exit_code, 0);
  // Without credentials the daemon is invisible.
  const test::ProcessResult anonymous =
      test::run_process({kBin + "/afsd-cmd", "--domain-id", "198", "--profile-file", "", "--timeout-s", "3", "enable"});
  EXPECT_EQ(anonymous.exit_code, 2) << anonymous.err;
  EXPECT_EQ(daemon.commands.load(), 1) << "only the operator's command may reach the daemon";

  // The monitor identity still reads telemetry.
  const test::ProcessResult view = test::run_process({kBin + "/afsd-monitor", "--json", "--domain-id", "198",
                                                      "--profile-file", profile("afsd-monitor"), "--duration-s", "8"});
  EXPECT_EQ(view.exit_code, 0) << view.err;
  EXPECT_NE(view.out.find("\"omega_asked_rpm\":100.0"), std::string::npos) << view.out << view.err;
}

TEST_F(SecureRig, FromAnotherHostOnlyTheOperatorSteersTheRig) {
  test::VethNamespace other_host;
  if (const std::string why = other_host.create(); !why.empty()) GTEST_SKIP() << why;
  config::DdsConfig c;
  c.domain_id = 226;
  c.profile_file = profile("afsd-feederd");
  c.clean_shm_on_start = false;
  SecureDaemon daemon(c);  // after the veth link exists, so the daemon's UDP covers it

  // Another host shares no /dev/shm: the operator's profile there without the shared-memory transport.
  std::ifstream in(profile("afsd-operator"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string shm = "<transport_id>afsd_shm</transport_id>";
  const auto at = text.find(shm, text.find("<userTransports>"));
  ASSERT_NE(at, std::string::npos) << text;
  text.erase(at, shm.size());
  const std::string remote_operator = (*pki_ / "profile-afsd-operator-udp.xml").string();
  std::ofstream(remote_operator) << text;

  const test::ProcessResult op = test::run_process(other_host.inside(
      {kBin + "/afsd-cmd", "--domain-id", "226", "--profile-file", remote_operator, "--timeout-s", "60", "enable"}));
  EXPECT_EQ(op.exit_code, 0) << op.err;
  EXPECT_EQ(daemon.commands.load(), 1);
  const test::ProcessResult anonymous = test::run_process(other_host.inside(
      {kBin + "/afsd-cmd", "--domain-id", "226", "--profile-file", "", "--timeout-s", "5", "enable"}));
  EXPECT_EQ(anonymous.exit_code, 2) << anonymous.err;
  EXPECT_EQ(daemon.commands.load(), 1) << "only the operator's command may reach the daemon";
}

}  // namespace
}  // namespace afsd::dds
