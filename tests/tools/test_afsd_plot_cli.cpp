// afsd-plot run as a process: the PNG it writes is read back with cairo and its pixels checked
// (size, series colours, marker positions on linear and log axes, reference line); each error
// exits 2 with one line naming the problem and writes nothing.
#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/picture_files.hpp"
#include "tests/support/process.hpp"

namespace {

namespace fs = std::filesystem;
using afsd::test::Image;
using afsd::test::load_png;
using afsd::test::run_process;

const std::string kTool = std::string(AFSD_BIN_DIR) + "/afsd-plot";

// The first palette colours of tools/plot/canvas.hpp (Tableau 10) and afsd-plot's reference-line grey.
constexpr std::uint32_t kBlue = 0x1f77b4;
constexpr std::uint32_t kOrange = 0xff7f0e;
constexpr std::uint32_t kGreen = 0x2ca02c;
constexpr std::uint32_t kRefGrey = 0x404040;

std::size_t count(const Image& img, std::uint32_t colour) {
  return static_cast<std::size_t>(std::count(img.rgb.begin(), img.rgb.end(), colour));
}

// A 4-connected patch of exactly one colour: the solid inside of a marker.
struct Blob {
  std::size_t pixels = 0;
  double cx = 0.0;
  double cy = 0.0;
};

std::vector<Blob> blobs(const Image& img, std::uint32_t colour) {
  std::vector<bool> seen(img.rgb.size(), false);
  std::vector<Blob> found;
  for (int y0 = 0; y0 < img.height; ++y0) {
    for (int x0 = 0; x0 < img.width; ++x0) {
      if (seen[static_cast<std::size_t>(y0 * img.width + x0)] || img.at(x0, y0) != colour) continue;
      Blob b;
      std::vector<std::pair<int, int>> stack{{x0, y0}};
      seen[static_cast<std::size_t>(y0 * img.width + x0)] = true;
      while (!stack.empty()) {
        const auto [x, y] = stack.back();
        stack.pop_back();
        ++b.pixels;
        b.cx += x;
        b.cy += y;
        for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= img.width || ny >= img.height) continue;
          const auto i = static_cast<std::size_t>(ny * img.width + nx);
          if (seen[i] || img.at(nx, ny) != colour) continue;
          seen[i] = true;
          stack.emplace_back(nx, ny);
        }
      }
      b.cx /= static_cast<double>(b.pixels);
      b.cy /= static_cast<double>(b.pixels);
      found.push_back(b);
    }
  }
  std::sort(found.begin(), found.end(), [](const Blob& a, const Blob& b) { return a.cx < b.cx; });
  return found;
}

double median_cy(std::vector<Blob> bs) {
  std::sort(bs.begin(), bs.end(), [](const Blob& a, const Blob& b) { return a.cy < b.cy; });
  return bs[bs.size() / 2].cy;
}

// The image rows in which one colour covers at least `share` of the width.
std::vector<int> rows_covered(const Image& img, std::uint32_t colour, double share) {
  std::vector<int> rows;
  for (int y = 0; y < img.height; ++y) {
    int n = 0;
    for (int x = 0; x < img.width; ++x) n += img.at(x, y) == colour ? 1 : 0;
    if (n >= share * img.width) rows.push_back(y);
  }
  return rows;
}

class PlotCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afsd-plot-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write_csv(const std::string& text) const {
    const fs::path path = dir_ / "data.csv";
    std::ofstream(path) << text;
    return path.string();
  }
  std::string out() const { return (dir_ / "out.png").string(); }
  afsd::test::ProcessResult plot(std::vector<std::string> args) const {
    args.insert(args.begin(), kTool);
    return run_process(args);
  }
  std::set<std::string> listing() const { return afsd::test::file_names(dir_); }

  fs::path dir_;
};

TEST_F(PlotCli, GroupColumnGivesOneColouredSeriesPerValue) {
  // Powder A low, powder B high, rows interleaved as a bench script writes them.
  const auto csv = write_csv(
      "omega_rpm,mfr_g_s,powder\n10,1,A\n10,6,B\n20,2,A\n20,7,B\n30,3,A\n30,8,B\n"
      "40,4,A\n40,9,B\n50,5,A\n50,10,B\n");
  const auto r = plot({"--csv", csv, "--x", "omega_rpm", "--y", "mfr_g_s", "--group", "powder", "--points", "--title",
                       "MFR", "--width-px", "640", "--height-px", "400", "--out", out()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  ASSERT_TRUE(fs::exists(out()));
  const Image img = load_png(out());
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 400);
  // Five markers and one legend swatch per series; no third series.
  const auto a = blobs(img, kBlue);
  const auto b = blobs(img, kOrange);
  EXPECT_EQ(a.size(), 6u);
  EXPECT_EQ(b.size(), 6u);
  EXPECT_EQ(count(img, kGreen), 0u);
  for (const auto& blob : a) EXPECT_GE(blob.pixels, 20u) << "a marker, not a stray antialiased pixel";
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_LT(median_cy(b), median_cy(a) - 50.0) << "powder B has the larger flow, so it is drawn higher";
}

TEST_F(PlotCli, SeveralYColumnsAreSeveralSeriesWithLinesByDefault) {
  const auto csv = write_csv("t_s,mfr_g_s,setpoint_g_s\n0,1,6\n1,2,6\n2,3,6\n3,4,6\n4,5,6\n");
  const auto both = plot({"--csv", csv, "--x", "t_s", "--y", "mfr_g_s,setpoint_g_s", "--out", out()});
  ASSERT_EQ(both.exit_code, 0) << both.err;
  const Image img = load_png(out());
  EXPECT_EQ(img.width, 800);
  EXPECT_EQ(img.height, 500);
  const std::size_t blue_with_lines = count(img, kBlue);
  EXPECT_GT(blue_with_lines, 0u);
  // The setpoint series is a horizontal line, so most of its pixels are exactly its colour.
  EXPECT_FALSE(rows_covered(img, kOrange, 0.5).empty());

  ASSERT_EQ(plot({"--csv", csv, "--x", "t_s", "--y", "mfr_g_s,setpoint_g_s", "--points", "--out", out()}).exit_code, 0);
  const Image points = load_png(out());
  EXPECT_LT(count(points, kBlue), blue_with_lines) << "--points alone draws no lines";
  EXPECT_TRUE(rows_covered(points, kOrange, 0.5).empty());
  EXPECT_EQ(blobs(points, kBlue).size(), 6u);  // five markers and the legend swatch

  ASSERT_EQ(plot({"--csv", csv, "--x", "t_s", "--y", "mfr_g_s,setpoint_g_s", "--lines", "--out", out()}).exit_code, 0);
  EXPECT_FALSE(rows_covered(load_png(out()), kOrange, 0.5).empty());
}

TEST_F(PlotCli, LogYSpacesDecadesEvenly) {
  const auto csv = write_csv("gap_mm,rf\n1,1\n2,10\n3,100\n4,1000\n");
  const auto r = plot({"--csv", csv, "--x", "gap_mm", "--y", "rf", "--log-y", "--points", "--out", out()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto log_markers = blobs(load_png(out()), kBlue);
  ASSERT_EQ(log_markers.size(), 4u) << "one series: no legend, only the four markers";
  const double step_x = log_markers[1].cx - log_markers[0].cx;
  const double step_y = log_markers[1].cy - log_markers[0].cy;
  EXPECT_GT(step_x, 100.0);
  EXPECT_LT(step_y, -50.0) << "larger values higher up";
  for (std::size_t i = 2; i < log_markers.size(); ++i) {
    EXPECT_NEAR(log_markers[i].cx - log_markers[i - 1].cx, step_x, 1.0);
    EXPECT_NEAR(log_markers[i].cy - log_markers[i - 1].cy, step_y, 1.0) << "each decade the same height";
  }

  // The same data on a linear axis is not evenly spaced: the check above can tell them apart.
  ASSERT_EQ(plot({"--csv", csv, "--x", "gap_mm", "--y", "rf", "--points", "--out", out()}).exit_code, 0);
  const auto linear_markers = blobs(load_png(out()), kBlue);
  ASSERT_EQ(linear_markers.size(), 4u);
  EXPECT_GT(std::abs(linear_markers[3].cy - linear_markers[2].cy),
            5.0 * std::abs(linear_markers[1].cy - linear_markers[0].cy));
}

TEST_F(PlotCli, ReferenceLineSitsAtItsValue) {
  const auto csv = write_csv("phi,nmfr_mm_s\n0.2,0.5\n0.4,0.7\n");
  const std::vector<std::string> args{"--csv", csv, "--x", "phi", "--y", "nmfr_mm_s", "--points", "--out", out()};
  ASSERT_EQ(plot(args).exit_code, 0);
  EXPECT_TRUE(rows_covered(load_png(out()), kRefGrey, 0.3).empty());

  auto with_line = args;
  with_line.insert(with_line.end(), {"--hline", "0.6:phi_j = 0.6"});
  const auto r = plot(with_line);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image img = load_png(out());
  const auto rows = rows_covered(img, kRefGrey, 0.3);
  ASSERT_FALSE(rows.empty()) << "a dashed line across the plot";
  const auto markers = blobs(img, kBlue);
  ASSERT_EQ(markers.size(), 2u);
  EXPECT_LT(rows.front(), markers[0].cy) << "0.6 is above the point at 0.5";
  EXPECT_GT(rows.back(), markers[1].cy) << "and below the point at 0.7";
}

TEST_F(PlotCli, SuccessReplacesOutputAndLeavesNoTemporaryFile) {
  const auto csv = write_csv("x,y\n1,2\n2,3\n");
  std::ofstream(out()) << "old";
  ASSERT_EQ(plot({"--csv", csv, "--x", "x", "--y", "y", "--out", out()}).exit_code, 0);
  EXPECT_EQ(load_png(out()).width, 800);
  EXPECT_EQ(listing(), (std::set<std::string>{"data.csv", "out.png"}));
}

TEST_F(PlotCli, ErrorsExitTwoWithOneLineAndWriteNothing) {
  struct Case {
    std::string csv;  // empty: no file at all
    std::vector<std::string> args;
    std::string needle;
  };
  const std::string data = (dir_ / "data.csv").string();
  const std::string good = "t_s,mfr_g_s,powder\n0,1,A\n1,2,A\n2,0,B\n";
  const std::vector<Case> cases{
      {"", {"--x", "t_s", "--y", "mfr_g_s"}, "--csv: " + data + ": cannot open the CSV file"},
      {"", {"--x", "t_s", "--y", "mfr_g_s", "--out"}, "--out"},
      {good, {"--x", "t_s", "--y", "phi"}, "--y: no column 'phi' in " + data + "; columns: t_s, mfr_g_s, powder"},
      {good, {"--x", "time", "--y", "mfr_g_s"}, "--x: no column 'time'"},
      {good, {"--x", "t_s", "--y", "mfr_g_s", "--group", "material"}, "--group: no column 'material'"},
      {"t_s,mfr_g_s\n0,1\n1,abc\n", {"--x", "t_s", "--y", "mfr_g_s"}, data + ":3: mfr_g_s: 'abc' is not a number"},
      {"t_s,mfr_g_s\n0,1\nnan,2\n", {"--x", "t_s", "--y", "mfr_g_s"}, data + ":3: t_s: 'nan' is not a number"},
      {"t_s,mfr_g_s\n0,1\n1,\n", {"--x", "t_s", "--y", "mfr_g_s"}, data + ":3: mfr_g_s: '' is not a number"},
      {"t_s,mfr_g_s\n0,1\n1\n", {"--x", "t_s", "--y", "mfr_g_s"}, data + ":3: expected 2 fields t_s,mfr_g_s, got 1"},
      {"t_s,mfr_g_s\n", {"--x", "t_s", "--y", "mfr_g_s"}, data + ": no data rows"},
      {"\n", {"--x", "t_s", "--y", "mfr_g_s"}, data + ": empty file"},
      {good, {"--x", "t_s", "--y", "mfr_g_s", "--log-y"}, data + ":4: mfr_g_s: 0 is not > 0"},
      {good, {"--x", "t_s", "--y", "mfr_g_s", "--hline", "jam"}, "--hline: 'jam'"},
      {"t_s,mfr_g_s\n0,1\n",
       {"--x", "t_s", "--y", "mfr_g_s", "--log-y", "--hline", "0:floor"},
       "--hline: 0 is not > 0"},
      {good, {"--x", "t_s", "--y", "mfr_g_s", "--width-px", "10"}, "--width-px"},
      {good,
       {"--x", "t_s", "--y", "mfr_g_s", "--out", (dir_ / "no-such-dir" / "p.png").string()},
       "--out: cannot write"},
  };
  for (const auto& c : cases) {
    fs::remove(data);
    if (!c.csv.empty()) write_csv(c.csv);
    std::ofstream(out()) << "old";
    std::vector<std::string> args{"--csv", data};
    args.insert(args.end(), c.args.begin(), c.args.end());
    if (std::find(args.begin(), args.end(), "--out") == args.end()) args.insert(args.end(), {"--out", out()});
    const auto r = plot(args);
    EXPECT_EQ(r.exit_code, 2) << c.needle << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << "want: " << c.needle << "\ngot:  " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    std::stringstream kept;
    kept << std::ifstream(out()).rdbuf();
    EXPECT_EQ(kept.str(), "old") << c.needle << ": a failed run leaves the previous output alone";
    std::set<std::string> expected{"out.png"};
    if (!c.csv.empty()) expected.insert("data.csv");
    EXPECT_EQ(listing(), expected) << c.needle << ": no temporary file left behind";
  }
}

TEST(PlotCliHelp, ListsTheOptions) {
  const auto r = run_process({kTool, "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--csv", "--group", "--log-y", "--hline", "--width-px", "--points"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
}

}  // namespace
