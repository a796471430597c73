// afsd-model run as a process: output, JSON keys and exit codes.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "models/feeder/feeder_model.hpp"
#include "tests/support/powders.hpp"
#include "tests/support/process.hpp"
#include "tests/support/yaml_edit.hpp"

namespace {

namespace fs = std::filesystem;
using afsd::test::run_process;

const std::string kTool = std::string(AFSD_BIN_DIR) + "/afsd-model";

afsd::test::ProcessResult model(std::vector<std::string> args) {
  args.insert(args.begin(), kTool);
  return run_process(args);
}

TEST(AfsdModelCli, JamJsonHasExactlyTheDocumentedKeys) {
  const auto r = model({"jam", "--powder", "A", "--gap-mm", "3", "--u-mm-s", "10", "--omega-rpm", "100", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"rf", "rf_crit", "omega_jam_rpm", "omega_knee_rpm", "mfr_g_s", "nmfr_mm_s",
                                         "jammed"}));
  EXPECT_TRUE(j["jammed"].is_boolean());
  EXPECT_TRUE(j["jammed"].get<bool>());  // paper 3.1.1: powder A jams at U 10 mm/s, 100 rpm
  EXPECT_DOUBLE_EQ(j["rf_crit"].get<double>(), 5.0);
  // Same numbers as the library.
  const afsd::feeder::FeederModel lib = afsd::test::shipped_model("A");
  const auto e = lib.evaluate({10.0, 100.0, 3.0});
  EXPECT_NEAR(j["rf"].get<double>(), e.rf, 1e-9);
  EXPECT_NEAR(j["omega_jam_rpm"].get<double>(), e.omega_jam_rpm, 1e-9);
  EXPECT_NEAR(j["mfr_g_s"].get<double>(), e.mfr_g_s, 1e-9);
}

TEST(AfsdModelCli, JamTextShowsVerdict) {
  const auto r = model({"jam", "--powder", "A", "--gap-mm", "3", "--u-mm-s", "10", "--omega-rpm", "30"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("verdict   free"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("omega_jam"), std::string::npos);
}

TEST(AfsdModelCli, TrafficStoppedGivesNullRfAndJammed) {
  const auto r = model({"jam", "--u-mm-s", "0", "--omega-rpm", "10", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["rf"].is_null());
  EXPECT_TRUE(j["jammed"].get<bool>());
}

TEST(AfsdModelCli, CommonOptionsGoBeforeOrAfterTheSubcommand) {
  const std::string config = std::string(AFSD_SOURCE_DIR) + "/config/afsd-feeder.yaml";
  const auto after = model({"jam", "--u-mm-s", "10", "--omega-rpm", "30", "--config", config, "--json"});
  ASSERT_EQ(after.exit_code, 0) << after.err;
  const auto before = model({"--config", config, "--json", "jam", "--u-mm-s", "10", "--omega-rpm", "30"});
  ASSERT_EQ(before.exit_code, 0) << before.err;
  EXPECT_EQ(nlohmann::json::parse(after.out), nlohmann::json::parse(before.out));
  // The --config after the subcommand is the one read.
  const auto missing = model({"jam", "--u-mm-s", "10", "--omega-rpm", "30", "--config", "/nonexistent/afsd.yaml"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/afsd.yaml"), std::string::npos) << missing.err;
}

TEST(AfsdModelCli, PowderByPath) {
  const std::string path = std::string(AFSD_SOURCE_DIR) + "/config/powders/B.yaml";
  const auto r = model({"jam", "--powder", path, "--u-mm-s", "10", "--omega-rpm", "100", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(r.out)["rf_crit"].get<double>(), 15.1);
}

TEST(AfsdModelCli, WindowSpansKneeToMarginBelowJam) {
  const auto r = model({"window", "--powder", "B", "--gap-mm", "3", "--u-mm-s", "10", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["omega_min_rpm"].get<double>(), 30.0, 1.0);
  const double high = std::min(0.8 * j["omega_jam_rpm"].get<double>(), 120.0);
  EXPECT_NEAR(j["omega_max_rpm"].get<double>(), high, 1e-9);
  EXPECT_LT(j["mfr_min_g_s"].get<double>(), j["mfr_max_g_s"].get<double>());
  EXPECT_TRUE(j["open"].get<bool>());
}

TEST(AfsdModelCli, InvertRoundTripsThroughJam) {
  const auto r = model({"invert", "--powder", "A", "--gap-mm", "3", "--u-mm-s", "20", "--mfr-g-s", "1.6", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double omega = nlohmann::json::parse(r.out)["omega_rpm"].get<double>();
  const auto back = model(
      {"jam", "--powder", "A", "--gap-mm", "3", "--u-mm-s", "20", "--omega-rpm", std::to_string(omega), "--json"});
  ASSERT_EQ(back.exit_code, 0);
  EXPECT_NEAR(nlohmann::json::parse(back.out)["mfr_g_s"].get<double>(), 1.6, 1e-4);
}

TEST(AfsdModelCli, InvertBelowFloorSaysSoAndFails) {
  const auto r = model({"invert", "--powder", "A", "--gap-mm", "3", "--u-mm-s", "20", "--mfr-g-s", "0.5"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.out.find("below the drag-out floor"), std::string::npos) << r.out;
}

TEST(AfsdModelCli, InvertAboveJamBoundarySaysSo) {
  const auto r = model({"invert", "--powder", "A", "--gap-mm", "3", "--u-mm-s", "10", "--mfr-g-s", "5"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.out.find("not reachable below the jam boundary"), std::string::npos) << r.out;
}

class FitCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("afsd-fit-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".csv");
  }
  void TearDown() override { fs::remove(path_); }
  void write(const std::string& text) { std::ofstream(path_) << text; }
  fs::path path_;
};

TEST_F(FitCsv, FitsAndListsWrongSide) {
  // Free below the powder A boundary, jammed above, one free point high up on the wrong side.
  write(
      "u_mm_s,omega_rpm,gap_mm,jammed\n10,10,3,0\n10,30,3,0\n10,60,3,0\n10,100,3,1\n10,120,3,1\n5,100,3,1\n"
      "20,30,3,0\n3,120,3,0\n");
  const auto r = model({"fit", "--powder", "A", "--csv", path_.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points"].get<int>(), 8);
  ASSERT_EQ(j["misclassified"].size(), 1u);
  EXPECT_EQ(j["misclassified"][0]["row"].get<int>(), 9);
  EXPECT_NEAR(j["confidence_percent"].get<double>(), 87.5, 1e-9);
}

TEST_F(FitCsv, MalformedRowNamesTheRow) {
  write("u_mm_s,omega_rpm,gap_mm,jammed\n10,10,3,0\n10,abc,3,1\n");
  const auto r = model({"fit", "--csv", path_.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(":3: omega_rpm: 'abc' is not a number"), std::string::npos) << r.err;
}

TEST_F(FitCsv, BadHeaderAndBadLabel) {
  write("u,omega,gap,jam\n10,10,3,0\n");
  EXPECT_NE(model({"fit", "--csv", path_.string()}).err.find("header"), std::string::npos);
  write("u_mm_s,omega_rpm,gap_mm,jammed\n10,10,3,maybe\n");
  const auto r = model({"fit", "--csv", path_.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(":2: jammed: 'maybe' must be 1/0, true/false or yes/no"), std::string::npos) << r.err;
}

// calibrate: the measured-points file of dem.measured_points_file, refitted as the daemon does.
TEST_F(FitCsv, CalibrateRecoversTheCoefficientsAndMovesTheKnee) {
  const afsd::feeder::PowderPhysics powder_a = afsd::test::shipped_powder("A").physics;
  const afsd::feeder::FeederModel truth({}, powder_a, {0.47, 0.31, 0.3});
  std::ostringstream csv;
  csv.precision(17);
  csv << "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n";
  for (const double u : {5.0, 10.0, 20.0}) {
    for (double omega = 5.0; omega <= 120.0; omega += 5.0) {
      if (truth.evaluate({u, omega, 3.0}).jammed) continue;
      csv << u << "," << omega << ",3," << truth.mfr_g_s({u, omega, 3.0}) << ",0\n";
    }
  }
  csv << "5,120,3,0.1,1\n5,100,3,0.1,1\n";  // jammed rows: verdicts only, their MFR is not fitted
  write(csv.str());
  const auto r = model({"calibrate", "--powder", "A", "--points", path_.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["phi_gap"].get<double>(), 0.47, 1e-9);
  EXPECT_NEAR(j["phi_screw_eta"].get<double>(), 0.31, 1e-9);
  EXPECT_TRUE(j["phi_gap_fitted"].get<bool>());
  EXPECT_TRUE(j["phi_screw_eta_fitted"].get<bool>());
  EXPECT_DOUBLE_EQ(j["phi_gap_before"].get<double>(), 0.55);
  EXPECT_EQ(j["phi_gap_verdict"], "fitted");
  EXPECT_EQ(j["phi_screw_eta_verdict"], "fitted");
  EXPECT_EQ(j["min_points_per_branch"].get<int>(), 3);  // the shipped dem.calibration_min_points_per_branch
  EXPECT_GE(j["phi_gap_points"].get<int>(), 3);
  EXPECT_GE(j["phi_screw_eta_points"].get<int>(), 3);
  EXPECT_LT(j["phi_gap_std_error"].get<double>(), 1e-6);  // exact data
  EXPECT_NEAR(j["phi_screw_eta_proposed"].get<double>(), 0.31, 1e-9);
  EXPECT_EQ(j["used_points"].get<std::size_t>() + 2, j["points"].get<std::size_t>());
  EXPECT_EQ(j["jammed_points"].get<int>(), 2);
  EXPECT_LT(j["rms_residual_g_s"].get<double>(), 1e-9);
  ASSERT_TRUE(j["rf_crit"].is_number());  // jammed and free rows: RF_crit refitted
  ASSERT_EQ(j["knees"].size(), 3u);       // one per (U, gap) of the file
  for (const auto& k : j["knees"]) {
    const double u = k["u_mm_s"].get<double>();
    EXPECT_NEAR(k["omega_knee_rpm"].get<double>(), truth.omega_knee_rpm(u, 3.0), 1e-6) << k.dump();
  }
}

TEST_F(FitCsv, CalibrateKeepsRfCritWithoutJammedRowsAndSaysSo) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n10,10,3,0.98,0\n20,10,3,1.82,0\n20,30,3,1.84,0\n");
  const auto r = model({"calibrate", "--points", path_.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("RF_crit       5 kept, from the powder file; fitted: none (needs jammed and free points: 0 "
                       "jammed, 3 free)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("phi_screw_eta 0.243 kept (0 points on its branch, 3 needed)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("phi_gap       0.55 -> "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(fitted, 3 points on its branch)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("U 20 mm/s, gap 3 mm: knee 71.7 -> "), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(model({"calibrate", "--points", path_.string(), "--json"}).out);
  EXPECT_TRUE(j["rf_crit"].is_null());
  EXPECT_TRUE(j["phi_gap_fitted"].get<bool>());
  EXPECT_FALSE(j["phi_screw_eta_fitted"].get<bool>());
  EXPECT_EQ(j["phi_screw_eta_verdict"], "too few points on its branch");
  EXPECT_TRUE(j["phi_screw_eta_std_error"].is_null());
}

// The scenario: the DEM's first point (U 10 mm/s, 50 rpm, gap 3 mm, 0.971 g/s, powder A)
// lies beyond the model's knee; once it refitted phi_screw_eta alone. It must change nothing, and
// say why, at the shipped minimum and at a minimum of one point per branch.
TEST_F(FitCsv, CalibrateOnOnePointKeepsBothCoefficientsAndSaysWhy) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n10,50,3,0.971,0\n");
  const auto r = model({"calibrate", "--powder", "A", "--points", path_.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("phi_gap       0.55 kept (0 points on its branch, 3 needed)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("phi_screw_eta 0.243 kept (1 point on its branch, 3 needed)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("knee 35.85 -> 35.85 rpm"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(model({"calibrate", "--powder", "A", "--points", path_.string(), "--json"}).out);
  EXPECT_DOUBLE_EQ(j["phi_gap"].get<double>(), 0.55);
  EXPECT_DOUBLE_EQ(j["phi_screw_eta"].get<double>(), 0.243);
  EXPECT_FALSE(j["phi_gap_fitted"].get<bool>());
  EXPECT_FALSE(j["phi_screw_eta_fitted"].get<bool>());
  EXPECT_TRUE(j["rf_crit"].is_null());

  // dem.calibration_min_points_per_branch 1 in a copy of the config: still kept, for want of a
  // standard error.
  const fs::path dir = fs::temp_directory_path() / ("afsd-calibrate-config-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::copy(fs::path(AFSD_SOURCE_DIR) / "config", dir, fs::copy_options::recursive);
  afsd::test::set_in_file(dir / "afsd-feeder.yaml", "dem.calibration_min_points_per_branch", 1);
  const auto lax = model({"--config", (dir / "afsd-feeder.yaml").string(), "calibrate", "--powder", "A", "--points",
                          path_.string(), "--json"});
  fs::remove_all(dir);
  ASSERT_EQ(lax.exit_code, 0) << lax.err;
  const auto k = nlohmann::json::parse(lax.out);
  EXPECT_EQ(k["min_points_per_branch"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(k["phi_gap"].get<double>(), 0.55);
  EXPECT_DOUBLE_EQ(k["phi_screw_eta"].get<double>(), 0.243);
  const std::string judged = k["phi_gap_points"].get<int>() == 1 ? "phi_gap" : "phi_screw_eta";
  EXPECT_EQ(k[judged + "_verdict"], "standard error undefined") << lax.out;
}

TEST_F(FitCsv, CalibrateRefusesABadRowNamingFileLineAndField) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n10,10,3,0.98,0\n10,30,3,-2,0\n");
  const auto r = model({"calibrate", "--points", path_.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(path_.string() + ":3: mfr_g_s: -2 is out of range"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n");
  const auto empty = model({"calibrate", "--points", path_.string()});
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("--points: " + path_.string() + ": no points after the header"), std::string::npos)
      << empty.err;
}

TEST(AfsdModelCliErrors, BadArgumentsExitNonZeroWithOneLine) {
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  const std::vector<Case> cases{
      {{"jam", "--powder", "Z", "--u-mm-s", "10", "--omega-rpm", "10"}, "--powder"},
      {{"jam", "--u-mm-s", "-1", "--omega-rpm", "10"}, "--u-mm-s"},
      {{"jam", "--u-mm-s", "10", "--omega-rpm", "-5"}, "--omega-rpm"},
      {{"jam", "--gap-mm", "0.9", "--u-mm-s", "10", "--omega-rpm", "10"}, "--gap-mm"},
      {{"jam", "--u-mm-s", "10"}, "--omega-rpm"},
      {{"fit", "--csv", "/nonexistent/obs.csv"}, "--csv"},
      {{"calibrate", "--points", "/nonexistent/measured.csv"}, "/nonexistent/measured.csv"},
      {{"calibrate", "--gap-mm", "3", "--points", "/tmp/measured.csv"}, "--gap-mm"},
      {{"--config", "/nonexistent/afsd.yaml", "window", "--u-mm-s", "10"}, "/nonexistent/afsd.yaml"},
      {{"window", "--u-mm-s", "fast"}, "--u-mm-s"},
  };
  for (const auto& c : cases) {
    const auto r = model(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args[0] << " " << c.needle;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST(AfsdModelCliErrors, HelpWorks) {
  const auto r = model({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("jam"), std::string::npos);
  EXPECT_NE(r.out.find("window"), std::string::npos);
}

}  // namespace
