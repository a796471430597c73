// dem.measured_points_file: the CSV of measured points for the calibration. Bad rows are refused at
// load with FILE:LINE: field: problem and the allowed range.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "config/measured_points.hpp"
#include "models/yaml/yaml_reader.hpp"

namespace afsd::config {
namespace {

class MeasuredPoints : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = std::filesystem::temp_directory_path() /
            ("afsd-measured-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".csv");
  }
  void TearDown() override { std::filesystem::remove(file_); }
  void write(const std::string& text) { std::ofstream(file_) << text; }
  // Loads expecting a ConfigError; returns its message.
  std::string error() {
    try {
      load_measured_points(file_, 0.91);
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "the file loaded but should have been refused";
    return "";
  }
  std::string at(int line) const { return file_.string() + ":" + std::to_string(line) + ": "; }

  std::filesystem::path file_;
};

TEST_F(MeasuredPoints, GoodRowsLoad) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\r\n20,100,3,1.25,0\n\n10,120,2,0.5,yes\n");
  const auto points = load_measured_points(file_, 0.91);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points[0].point.u_mm_s, 20.0);
  EXPECT_DOUBLE_EQ(points[0].point.omega_rpm, 100.0);
  EXPECT_DOUBLE_EQ(points[0].point.gap_mm, 3.0);
  EXPECT_DOUBLE_EQ(points[0].mfr_g_s, 1.25);
  EXPECT_FALSE(points[0].jammed);
  EXPECT_TRUE(points[1].jammed);
}

TEST_F(MeasuredPoints, WrongHeaderNamesLineOne) {
  write("u,omega,gap,mfr,jammed\n20,100,3,1,0\n");
  EXPECT_EQ(error().rfind(at(1) + "header 'u,omega,gap,mfr,jammed' must be u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed", 0),
            0u);
}

TEST_F(MeasuredPoints, NotANumberNamesLineAndField) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n20,100,3,1,0\n20,fast,3,1,0\n");
  EXPECT_EQ(error(), at(3) + "omega_rpm: 'fast' is not a number; allowed 0 <= value <= 3000 rpm");
}

TEST_F(MeasuredPoints, OutOfRangeNamesFieldAndRange) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n-5,100,3,1,0\n");
  EXPECT_EQ(error(), at(2) + "u_mm_s: -5 is out of range; allowed 0 <= value <= 1000 mm/s");
}

TEST_F(MeasuredPoints, GapBelowTheParticleSizeIsRefused) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n20,100,0.5,1,0\n");
  EXPECT_EQ(error(), at(2) + "gap_mm: 0.5 is out of range; allowed 0.91 < value <= 50 mm (above the powder's d50_mm)");
}

TEST_F(MeasuredPoints, BadBooleanNamesJammed) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n20,100,3,1,maybe\n");
  EXPECT_EQ(error(), at(2) + "jammed: 'maybe' must be 1/0, true/false or yes/no");
}

TEST_F(MeasuredPoints, WrongFieldCountNamesTheLine) {
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n20,100,3,1\n");
  EXPECT_EQ(error(), at(2) + "expected 5 fields u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed, got 4");
  write("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n20,100,3,1,\n");
  EXPECT_EQ(error(), at(2) + "jammed: '' must be 1/0, true/false or yes/no");
}

TEST_F(MeasuredPoints, MissingFileIsAnError) {
  EXPECT_EQ(error(), file_.string() + ": cannot open the measured points file");
}

}  // namespace
}  // namespace afsd::config
