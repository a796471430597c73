// afsd-dem sweep against a real one-node Slurm (munged, slurmctld and slurmd started by
// scripts/slurm-one-node.sh under the test's directory): the grid runs as a job array after the
// bed-settling job, a point whose task was cancelled is reported by --collect and resubmitted
// alone, and the points CSV is what `afsd-model calibrate` reads. The reduced feeder case, from the
// dem_settled_bed fixture's cache.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "config/measured_points.hpp"
#include "tests/support/dem_config.hpp"
#include "tests/support/process.hpp"

namespace {

namespace fs = std::filesystem;
using afsd::test::run_process;

const std::string kBin = AFSD_BIN_DIR;
const std::string kSource = AFSD_SOURCE_DIR;

std::string read_text(const fs::path& file) {
  std::stringstream s;
  s << std::ifstream(file).rdbuf();
  return s.str();
}

class SweepSlurm : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::getuid() != 0) GTEST_SKIP() << "a one-node Slurm needs root here (CI runs as root)";
    dir_ = fs::temp_directory_path() / ("afsd-sweep-slurm-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    config_ = afsd::test::write_reduced_config(dir_ / "config", "off");
    const auto started = run_process({kSource + "/scripts/slurm-one-node.sh", "start", (dir_ / "slurm").string()});
    ASSERT_EQ(started.exit_code, 0) << started.err;
    ::setenv("SLURM_CONF", (dir_ / "slurm" / "slurm.conf").c_str(), 1);
    slurm_started_ = true;
  }
  void TearDown() override {
    if (slurm_started_) run_process({kSource + "/scripts/slurm-one-node.sh", "stop", (dir_ / "slurm").string()});
  }

  afsd::test::ProcessResult dem(std::vector<std::string> args) {
    args.insert(args.begin(), kBin + "/afsd-dem");
    return run_process(args);
  }

  // The job array's ID from the submission's report.
  static std::string array_id(const std::string& out) {
    std::smatch m;
    return std::regex_search(out, m, std::regex("as job array ([0-9]+)")) ? m[1].str() : "";
  }

  // Until Slurm holds no job of this sweep (queued or running): the scheduler's own state, not a time.
  bool wait_until_queue_empty(double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < until) {
      const auto q = run_process({"/usr/bin/squeue", "-h", "-o", "%i %T"});
      if (q.exit_code == 0 && q.out.find_first_not_of(" \n") == std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    return false;
  }

  fs::path dir_;
  fs::path config_;
  bool slurm_started_ = false;
};

TEST_F(SweepSlurm, ACancelledPointIsReportedAndResubmittedAlone) {
  const fs::path grid = dir_ / "grid.csv";
  std::ofstream(grid) << "u_mm_s,omega_rpm,gap_mm\n20,100,3\n10,60,3\n";
  const fs::path shared = dir_ / "shared";
  const auto submitted =
      dem({"sweep", "--slurm", "--grid", grid.string(), "--dir", shared.string(), "--config", config_.string(),
           "--cache-dir", afsd::test::dem_test_cache_dir(), "--cpus-per-task", "1"});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err << submitted.out;
  const std::string job = array_id(submitted.out);
  ASSERT_FALSE(job.empty()) << submitted.out;
  // The second point's task is cancelled while the array still waits for the settling job.
  const auto cancelled = run_process({"/usr/bin/scancel", job + "_1"});
  ASSERT_EQ(cancelled.exit_code, 0) << cancelled.err;
  ASSERT_TRUE(wait_until_queue_empty(600.0)) << "the sweep's jobs did not end";

  auto collected = dem({"sweep", "--collect", shared.string()});
  EXPECT_EQ(collected.exit_code, 3) << collected.out << collected.err;
  EXPECT_NE(collected.out.find("1 of 2 points"), std::string::npos) << collected.out;
  EXPECT_NE(collected.out.find("no result: u10-w60-g3"), std::string::npos) << collected.out;
  EXPECT_NE(collected.out.find("--missing"), std::string::npos) << collected.out;
  EXPECT_TRUE(fs::exists(shared / "runs" / "u20-w100-g3.json"));

  const auto resubmitted = dem({"sweep", "--slurm", "--dir", shared.string(), "--missing", "--cpus-per-task", "1"});
  ASSERT_EQ(resubmitted.exit_code, 0) << resubmitted.err << resubmitted.out;
  EXPECT_NE(resubmitted.out.find("submitted 1 point(s) of 2"), std::string::npos) << resubmitted.out;
  EXPECT_NE(resubmitted.out.find("(tasks 1)"), std::string::npos) << resubmitted.out;
  ASSERT_TRUE(wait_until_queue_empty(600.0)) << "the resubmitted point did not end";

  collected = dem({"sweep", "--collect", shared.string()});
  EXPECT_EQ(collected.exit_code, 0) << collected.out << collected.err;
  const auto points = afsd::config::load_measured_points(shared / "dem-sweep-points.csv", 0.0);
  ASSERT_EQ(points.size(), 2u) << read_text(shared / "dem-sweep-points.csv");
  const std::string jam = read_text(shared / "dem-sweep-jam.csv");
  EXPECT_EQ(jam.rfind("u_mm_s,omega_rpm,gap_mm,jammed\n20,100,3,", 0), 0u) << jam;
  EXPECT_NE(jam.find("\n10,60,3,"), std::string::npos) << jam;
  // Nothing left to do: a third submission submits nothing.
  const auto again = dem({"sweep", "--slurm", "--dir", shared.string(), "--missing"});
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_NE(again.out.find("nothing to submit"), std::string::npos) << again.out;
}

TEST_F(SweepSlurm, ABadGridIsRefusedBeforeAnythingIsWrittenOrSubmitted) {
  const fs::path grid = dir_ / "bad.csv";
  std::ofstream(grid) << "u_mm_s,omega_rpm,gap_mm\n20,100,3\n20,5000,3\n";
  const fs::path shared = dir_ / "bad-shared";
  const auto r = dem({"sweep", "--slurm", "--grid", grid.string(), "--dir", shared.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("bad.csv:3: omega_rpm"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("-3000"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(shared));
  const auto q = run_process({"/usr/bin/squeue", "-h"});
  EXPECT_EQ(q.out, "");
}

}  // namespace
