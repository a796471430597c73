// DDS Security as config/security/ ships it, with a PKI from make-dev-pki.sh: an operator identity
// steers the daemon, a monitor identity reads telemetry but may not send commands, and a participant
// without credentials sees nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "daemon/dds/dds_bridge.hpp"
#include "dds_test_support.hpp"
#include "tests/support/process.hpp"

namespace afsd::dds {
namespace {

namespace fs = std::filesystem;
const std::string kBin = AFSD_BIN_DIR;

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
  DdsBridge bridge(c);
  std::atomic<bool> stop{false};
  std::atomic<int> commands{0};
  std::thread daemon([&] {
    while (!stop) {
      CommandSample command;
      while (bridge.pop_command(command)) {
        ++commands;
        bridge.push_reply(make_reply(command, true));
      }
      SetpointSample s;
      s.omega_asked_rpm = 100.0;
      bridge.push_setpoint(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });

  const test::ProcessResult op = test::run_process({kBin + "/afsd-cmd", "--domain-id", "198", "--profile-file",
                                                    profile("afsd-operator"), "--timeout-s", "30", "enable"});
  EXPECT_EQ(op.exit_code, 0) << op.err;
  EXPECT_EQ(commands.load(), 1);

  // The monitor's permissions do not allow publishing on afsd/command: Fast DDS refuses the writer.
  const test::ProcessResult monitor_cmd = test::run_process({kBin + "/afsd-cmd", "--domain-id", "198", "--profile-file",
                                                             profile("afsd-monitor"), "--timeout-s", "3", "enable"});
  EXPECT_NE(monitor_cmd.exit_code, 0);
  // Without credentials the daemon is invisible.
  const test::ProcessResult anonymous =
      test::run_process({kBin + "/afsd-cmd", "--domain-id", "198", "--profile-file", "", "--timeout-s", "3", "enable"});
  EXPECT_EQ(anonymous.exit_code, 2) << anonymous.err;
  EXPECT_EQ(commands.load(), 1) << "only the operator's command may reach the daemon";

  // The monitor identity still reads telemetry.
  const test::ProcessResult view = test::run_process({kBin + "/afsd-monitor", "--json", "--domain-id", "198",
                                                      "--profile-file", profile("afsd-monitor"), "--duration-s", "8"});
  EXPECT_EQ(view.exit_code, 0) << view.err;
  EXPECT_NE(view.out.find("\"omega_asked_rpm\":100.0"), std::string::npos) << view.out << view.err;

  stop = true;
  daemon.join();
}

}  // namespace
}  // namespace afsd::dds
