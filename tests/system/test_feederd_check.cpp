// afsd-feederd --check as a process, and which config a program reads by default: the source tree's
// from the build tree, the installed one from anywhere else (docs/install.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/process.hpp"
#include "tests/support/yaml_edit.hpp"

namespace {

namespace fs = std::filesystem;
using afsd::test::run_process;

const std::string kDaemon = std::string(AFSD_BIN_DIR) + "/afsd-feederd";
const fs::path kShippedConfig = fs::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml";

class FeederdCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afsd-check-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::copy(fs::path(AFSD_SOURCE_DIR) / "config", dir_, fs::copy_options::recursive);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The copy's config with one key set.
  template <typename T>
  fs::path edited(const std::string& dotted_key, const T& value) {
    afsd::test::set_in_file(dir_ / "afsd-feeder.yaml", dotted_key, value);
    return dir_ / "afsd-feeder.yaml";
  }

  // The 1-based line of the file that holds `key:`.
  int line_holding(const fs::path& file, const std::string& key) {
    std::ifstream in(file);
    int n = 0;
    for (std::string line; std::getline(in, line);) {
      ++n;
      if (line.find(key + ":") != std::string::npos) return n;
    }
    return 0;
  }

  fs::path dir_;
};

TEST_F(FeederdCheck, AValidConfigExitsZeroWithoutStartingAnything) {
  // can0 does not exist here: a start would fail on the bus, the check does not open it.
  const fs::path config = edited("can.interface", "can0");
  const auto r = run_process({kDaemon, "--config", config.string(), "--check"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, config.string() + ": valid (powder A, CAN can0)\n");
}

TEST_F(FeederdCheck, AnInvalidConfigExitsTwoNamingFileLineAndKey) {
  const fs::path config = edited("control.loop_rate_hz", 5000.0);
  const auto r = run_process({kDaemon, "--config", config.string(), "--check"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(config.string() + ":" + std::to_string(line_holding(config, "loop_rate_hz")) +
                       ": control.loop_rate_hz: 5000 is out of range"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(FeederdCheck, AFileTheConfigNamesIsCheckedToo) {
  const fs::path config = edited("powder", "Q");
  const auto r = run_process({kDaemon, "--config", config.string(), "--check"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("Q.yaml"), std::string::npos) << r.err;
}

TEST(DefaultConfig, TheBuildTreeReadsTheSourceConfig) {
  const auto r = run_process({kDaemon, "--check"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind(kShippedConfig.string() + ": valid", 0), 0u) << r.out;
}

TEST(DefaultConfig, AnInstalledProgramReadsTheInstalledConfig) {
  // The same program outside the build tree's bin/ looks for AFSD_INSTALLED_CONFIG_DIR's file.
  const fs::path dir = fs::temp_directory_path() / ("afsd-installed-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(kDaemon, dir / "afsd-feederd", fs::copy_options::overwrite_existing);
  const auto help = run_process({(dir / "afsd-feederd").string(), "--help"});
  const auto check = run_process({(dir / "afsd-feederd").string(), "--check"});
  fs::remove_all(dir);
  const std::string installed = std::string(AFSD_INSTALLED_CONFIG_DIR) + "/afsd-feeder.yaml";
  EXPECT_NE(help.out.find(installed), std::string::npos) << help.out;
  if (fs::exists(installed)) {
    EXPECT_EQ(check.out.rfind(installed + ": valid", 0), 0u) << check.out << check.err;
  } else {
    EXPECT_EQ(check.exit_code, 2);
    EXPECT_NE(check.err.find(installed + ": cannot open the file"), std::string::npos) << check.err;
  }
}

}  // namespace
