// afsd-model map and curves run as processes: the PNG is read back with cairo and sampled where the
// model (built here from the same config) puts the jam region, the free region, the margin line, the
// knee, the curves, their knees and jam speeds and the points, through the value-to-pixel mapping the
// command's --json reports; the size; SVG and PDF output; and that a bad argument exits 2 with one
// line naming the option and writes nothing.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "config/feeder_config.hpp"
#include "models/feeder/feeder_model.hpp"
#include "tests/support/config_files.hpp"
#include "tests/support/picture_files.hpp"
#include "tests/support/process.hpp"
#include "tools/plot/feeder_figures.hpp"

namespace {

namespace fs = std::filesystem;
using afsd::test::Image;
using afsd::test::load_png;
using afsd::test::run_process;

const std::string kTool = std::string(AFSD_BIN_DIR) + "/afsd-model";

// The colours the figures document (tools/plot/feeder_figures.hpp) and the curves' first two
// (tools/plot/canvas.hpp's palette).
constexpr std::uint32_t kJamFill = afsd::plot::kJamFillHex;
constexpr std::uint32_t kMargin = afsd::plot::kMarginLineHex;
constexpr std::uint32_t kKnee = afsd::plot::kKneeLineHex;
constexpr std::uint32_t kContour = afsd::plot::kContourHex;
constexpr std::uint32_t kFree = afsd::plot::kFreePointHex;
constexpr std::uint32_t kJammed = afsd::plot::kJammedPointHex;
constexpr std::uint32_t kRing = afsd::plot::kWrongSideHex;
constexpr std::uint32_t kKneeMark = afsd::plot::kKneeMarkHex;
constexpr std::uint32_t kJamMark = afsd::plot::kJamBoundaryHex;
constexpr std::uint32_t kCurve0 = 0x1f77b4;
constexpr std::uint32_t kCurve1 = 0xff7f0e;

// The picture's mapping from --json: plot_area_px and the two linear axes.
struct Mapping {
  double left, top, right, bottom;
  double x_min, x_max, y_min, y_max;
  std::string x_quantity, y_quantity;

  explicit Mapping(const nlohmann::json& j)
      : left(j.at("plot_area_px").at("left")),
        top(j.at("plot_area_px").at("top")),
        right(j.at("plot_area_px").at("right")),
        bottom(j.at("plot_area_px").at("bottom")),
        x_min(j.at("x").at("min")),
        x_max(j.at("x").at("max")),
        y_min(j.at("y").at("min")),
        y_max(j.at("y").at("max")),
        x_quantity(j.at("x").at("quantity")),
        y_quantity(j.at("y").at("quantity")) {}
  double px_x(double v) const { return left + (v - x_min) / (x_max - x_min) * (right - left); }
  double px_y(double v) const { return bottom - (v - y_min) / (y_max - y_min) * (bottom - top); }
};

// The pixels within `radius` of the pixel holding (x, y), by colour.
std::map<std::uint32_t, int> patch(const Image& img, double x, double y, int radius) {
  std::map<std::uint32_t, int> colours;
  const int cx = static_cast<int>(std::floor(x));
  const int cy = static_cast<int>(std::floor(y));
  for (int j = cy - radius; j <= cy + radius; ++j) {
    for (int i = cx - radius; i <= cx + radius; ++i) {
      if (i >= 0 && j >= 0 && i < img.width && j < img.height) ++colours[img.at(i, j)];
    }
  }
  return colours;
}

int share(const Image& img, double x, double y, int radius, std::uint32_t colour) {
  const auto p = patch(img, x, y, radius);
  const auto it = p.find(colour);
  return it == p.end() ? 0 : it->second;
}

// Some pixel within `radius` is `colour` laid over white at 30 % or more, as the pixels of a thin
// antialiased line are: every channel the same share of the way from 255 to the colour's.
bool tinted(const Image& img, double x, double y, int radius, std::uint32_t colour) {
  auto channel = [](std::uint32_t c, int shift) { return static_cast<double>((c >> shift) & 0xffu); };
  for (const auto& [p, n] : patch(img, x, y, radius)) {
    double share_lo = 1.0e9;
    double share_hi = -1.0e9;
    bool white_where_the_colour_is = true;
    for (const int shift : {16, 8, 0}) {
      const double span = 255.0 - channel(colour, shift);
      const double drop = 255.0 - channel(p, shift);
      if (span < 40.0) {
        white_where_the_colour_is = white_where_the_colour_is && drop < 40.0;
        continue;
      }
      share_lo = std::min(share_lo, drop / span);
      share_hi = std::max(share_hi, drop / span);
    }
    if (white_where_the_colour_is && share_hi - share_lo < 0.15 && share_lo >= 0.3) return true;
  }
  return false;
}

std::string hex(std::uint32_t c) {
  char t[16];
  std::snprintf(t, sizeof t, "%06x", c);
  return t;
}

// Pixels of `colour` on a circle of `radius` around (x, y), of 32 samples.
int on_circle(const Image& img, double x, double y, double radius, std::uint32_t colour) {
  int n = 0;
  for (int k = 0; k < 32; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 32.0;
    const int i = static_cast<int>(std::floor(x + radius * std::cos(a)));
    const int j = static_cast<int>(std::floor(y + radius * std::sin(a)));
    n += img.at(i, j) == colour ? 1 : 0;
  }
  return n;
}

class ModelFigures : public afsd::test::ConfigFiles {
 protected:
  void SetUp() override {
    ConfigFiles::SetUp();
    out_dir_ = dir_ / "out";
    fs::create_directories(out_dir_);
  }

  afsd::test::ProcessResult model(std::vector<std::string> args) const {
    args.insert(args.begin(), kTool);
    return run_process(args);
  }
  // The command with --config, --json and --out; its JSON (the test fails on a non-zero exit).
  nlohmann::json draw(std::vector<std::string> args, const fs::path& out) const {
    args.insert(args.end(), {"--config", config().string(), "--json", "--out", out.string()});
    const auto r = model(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
  }
  // The command drawn as a width x height PNG: its JSON, the picture read back (its size checked)
  // and the mapping, whose axes must carry these quantities; none when the command failed.
  struct Drawn {
    nlohmann::json json;
    Image image;
    Mapping mapping;
  };
  std::optional<Drawn> draw_png(std::vector<std::string> args, const fs::path& out, int width, int height,
                                const std::string& x_quantity, const std::string& y_quantity) const {
    args.insert(args.end(), {"--width-px", std::to_string(width), "--height-px", std::to_string(height)});
    const auto j = draw(args, out);
    if (j.empty()) return std::nullopt;
    Drawn d{j, load_png(out), Mapping(j)};
    EXPECT_EQ(d.image.width, width);
    EXPECT_EQ(d.image.height, height);
    EXPECT_EQ(d.mapping.x_quantity, x_quantity);
    EXPECT_EQ(d.mapping.y_quantity, y_quantity);
    EXPECT_EQ(j["x"]["scale"], "linear");
    EXPECT_EQ(j["y"]["scale"], "linear");
    EXPECT_EQ(d.mapping.x_min, 0.0);
    EXPECT_EQ(d.mapping.y_min, 0.0);
    EXPECT_GT(d.mapping.left, 0.0);
    EXPECT_GT(d.mapping.top, 0.0);
    EXPECT_LT(d.mapping.right, width);
    EXPECT_LT(d.mapping.bottom, height);
    return d;
  }
  afsd::feeder::FeederModel feeder_model() const {
    return afsd::config::with_powder(afsd::config::load_feeder_config(config()), "A").model();
  }
  double margin() const { return afsd::config::load_feeder_config(config()).control.jam_margin_fraction; }
  fs::path write_points(const std::string& text) const {
    const fs::path p = dir_ / "points.csv";
    std::ofstream(p) << text;
    return p;
  }
  std::set<std::string> listing() const { return afsd::test::file_names(out_dir_); }

  fs::path out_dir_;
};

TEST_F(ModelFigures, MapShadesTheJamRegionAndDrawsTheMarginAndKneeWhereTheModelPutsThem) {
  const auto d =
      draw_png({"map", "--powder", "A", "--gap-mm", "3"}, out_dir_ / "map.png", 1000, 700, "u_mm_s", "omega_rpm");
  ASSERT_TRUE(d);
  const auto& [j, img, m] = *d;
  EXPECT_GE(m.x_max, 30.0) << "the drive's u_max_mm_s is in view";
  EXPECT_GE(m.y_max, 120.0) << "the drive's omega_max_rpm is in view";

  const auto model = feeder_model();
  const double gap = 3.0;
  // Above and below the boundary by 6 %, at several U: the shade follows RF > RF_crit.
  for (const double u : {4.0, 8.0, 12.0}) {
    const double omega_jam = model.omega_jam_rpm(u, gap);
    ASSERT_LT(1.06 * omega_jam, m.y_max) << u;
    ASSERT_TRUE(model.evaluate({u, 1.06 * omega_jam, gap}).jammed);
    ASSERT_FALSE(model.evaluate({u, 0.94 * omega_jam, gap}).jammed);
    EXPECT_GE(share(img, m.px_x(u), m.px_y(1.06 * omega_jam), 2, kJamFill), 13)
        << "U " << u << ": just above omega_jam is the jam region";
    EXPECT_EQ(share(img, m.px_x(u), m.px_y(0.94 * omega_jam), 2, kJamFill), 0)
        << "U " << u << ": just below omega_jam is not";
  }
  // Deep inside each region.
  EXPECT_GE(share(img, m.px_x(3.0), m.px_y(0.9 * m.y_max), 3, kJamFill), 40);
  EXPECT_EQ(share(img, m.px_x(25.0), m.px_y(20.0), 3, kJamFill), 0);
  EXPECT_GT(share(img, m.px_x(27.0), m.px_y(30.0), 3, 0xffffff), 40)
      << "the free region is white, away from grid lines";

  // The margin line the daemon enforces, (1 - margin) omega_jam(U), and the knee omega_c(U).
  const double keep = 1.0 - margin();
  for (const double u : {6.0, 10.0, 14.0}) {
    const double on_line = keep * model.omega_jam_rpm(u, gap);
    EXPECT_GT(share(img, m.px_x(u), m.px_y(on_line), 2, kMargin), 0) << "U " << u << ": margin line";
    const double halfway = 0.5 * (1.0 + keep) * model.omega_jam_rpm(u, gap);
    EXPECT_EQ(share(img, m.px_x(u), m.px_y(halfway), 2, kMargin), 0) << "U " << u << ": off the line";
  }
  for (const double u : {10.0, 20.0}) {
    EXPECT_GT(share(img, m.px_x(u), m.px_y(model.omega_knee_rpm(u, gap)), 2, kKnee), 0) << "U " << u << ": knee";
  }
  // MFR contours where the model's MFR has the level, in the free region: looked for at a third and
  // two thirds of the U over which the level is reachable in view (a label's white box may hide the
  // line at one of them).
  ASSERT_GE(j["mfr_contours_g_s"].size(), 2u);
  for (const auto& level : j["mfr_contours_g_s"]) {
    std::vector<std::pair<double, double>> on_contour;  // (U, omega)
    for (int i = 1; i < 60; ++i) {
      const double u = m.x_max * i / 60.0;
      const auto inv = model.invert(level.get<double>(), u, gap, model.omega_jam_rpm(u, gap));
      if (inv.status == afsd::feeder::InversionStatus::kOk && inv.omega_rpm < m.y_max) {
        on_contour.emplace_back(u, inv.omega_rpm);
      }
    }
    ASSERT_GE(on_contour.size(), 3u) << level << " g/s";
    int seen = 0;
    for (const auto& [u, omega] : {on_contour[on_contour.size() / 3], on_contour[2 * on_contour.size() / 3]}) {
      seen += tinted(img, m.px_x(u), m.px_y(omega), 2, kContour) ? 1 : 0;
    }
    EXPECT_GE(seen, 1) << level << " g/s";
  }
  EXPECT_FALSE(tinted(img, m.px_x(27.0), m.px_y(30.0), 3, kContour)) << "no contour where none is";
}

TEST_F(ModelFigures, MapMarginLineFollowsTheConfiguredMargin) {
  set("control.jam_margin_fraction", 0.5);
  const fs::path out = out_dir_ / "map.png";
  const auto j = draw({"map", "--powder", "A", "--gap-mm", "3"}, out);
  ASSERT_FALSE(j.empty());
  EXPECT_DOUBLE_EQ(j["jam_margin_fraction"].get<double>(), 0.5);
  const Image img = load_png(out);
  EXPECT_EQ(img.width, 900);
  EXPECT_EQ(img.height, 600);
  const Mapping m(j);
  const auto model = feeder_model();
  const double u = 12.0;
  EXPECT_GT(share(img, m.px_x(u), m.px_y(0.5 * model.omega_jam_rpm(u, 3.0)), 2, kMargin), 0);
  EXPECT_EQ(share(img, m.px_x(u), m.px_y(0.8 * model.omega_jam_rpm(u, 3.0)), 2, kMargin), 0)
      << "no line where the shipped margin 0.2 would put it";
}

TEST_F(ModelFigures, MapMarksPointsAndRingsThoseOnTheWrongSide) {
  const auto model = feeder_model();
  // Observed: two where the model agrees, two where it does not, one at another gap.
  const auto points = write_points(
      "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n"
      "25,40,3,1.5,0\n"   // free, model free
      "5,100,3,0,1\n"     // jammed, model jammed
      "20,30,3,0,1\n"     // jammed where the model says free
      "5,60,3.0,0.4,0\n"  // free where the model says jammed
      "10,50,1,0.3,0\n");
  ASSERT_FALSE(model.evaluate({25, 40, 3}).jammed);
  ASSERT_TRUE(model.evaluate({5, 100, 3}).jammed);
  ASSERT_FALSE(model.evaluate({20, 30, 3}).jammed);
  ASSERT_TRUE(model.evaluate({5, 60, 3}).jammed);
  const fs::path out = out_dir_ / "map.png";
  const auto j = draw({"map", "--powder", "A", "--gap-mm", "3", "--points", points.string()}, out);
  ASSERT_FALSE(j.empty());
  EXPECT_EQ(j["points"], 4);
  EXPECT_EQ(j["points_wrong_side"], 2);
  EXPECT_EQ(j["points_other_gap"], 1);
  const Image img = load_png(out);
  const Mapping m(j);
  struct Expect {
    double u, omega;
    std::uint32_t marker;
    bool ringed;
  };
  for (const Expect& e : {Expect{25, 40, kFree, false}, Expect{5, 100, kJammed, false}, Expect{20, 30, kJammed, true},
                          Expect{5, 60, kFree, true}}) {
    const double x = m.px_x(e.u);
    const double y = m.px_y(e.omega);
    EXPECT_GE(share(img, x, y, 1, e.marker), 9) << e.u << "," << e.omega << ": " << hex(img.at(int(x), int(y)));
    const int ring = on_circle(img, x, y, 8.5, kRing);
    if (e.ringed) {
      EXPECT_GE(ring, 24) << e.u << "," << e.omega << ": ringed";
    } else {
      EXPECT_EQ(ring, 0) << e.u << "," << e.omega << ": not ringed";
    }
  }
  // The point at gap 1 mm is not drawn at its (U, omega).
  EXPECT_EQ(share(img, m.px_x(10), m.px_y(50), 1, kFree), 0);

  // A jam observations file (afsd-model fit's format) is read too.
  const auto observations = write_points("u_mm_s,omega_rpm,gap_mm,jammed\n20,30,3,1\n");
  const auto k = draw({"map", "--powder", "A", "--gap-mm", "3", "--points", observations.string()}, out);
  EXPECT_EQ(k["points"], 1);
  EXPECT_EQ(k["points_wrong_side"], 1);
}

TEST_F(ModelFigures, MapWritesSvgAndPdfWithTheSameLayout) {
  const auto png = draw({"map", "--powder", "A", "--gap-mm", "3"}, out_dir_ / "map.png");
  const auto svg = draw({"map", "--powder", "A", "--gap-mm", "3"}, out_dir_ / "map.svg");
  const auto pdf = draw({"map", "--powder", "A", "--gap-mm", "3"}, out_dir_ / "map.PDF");
  for (const auto* j : {&svg, &pdf}) {
    EXPECT_EQ((*j)["plot_area_px"], png["plot_area_px"]);
    EXPECT_EQ((*j)["x"], png["x"]);
    EXPECT_EQ((*j)["y"], png["y"]);
  }
  std::stringstream s;
  s << std::ifstream(out_dir_ / "map.svg").rdbuf();
  EXPECT_NE(s.str().find("<svg"), std::string::npos);
  EXPECT_NE(s.str().find("width=\"900"), std::string::npos) << s.str().substr(0, 300);
  std::stringstream p;
  p << std::ifstream(out_dir_ / "map.PDF").rdbuf();
  EXPECT_EQ(p.str().rfind("%PDF-", 0), 0u);
  EXPECT_EQ(listing(), (std::set<std::string>{"map.png", "map.svg", "map.PDF"}));
}

TEST_F(ModelFigures, CurvesRunToTheJamSpeedWithTheKneeAndJamSpeedMarked) {
  const auto points = write_points(
      "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n"
      "10,30,3,0.7,0\n"
      "20,60,3,1.3,0\n"
      "15,60,3,1.0,0\n");  // a U with no curve: not drawn
  const auto d =
      draw_png({"curves", "--powder", "A", "--gap-mm", "3", "--u-mm-s", "10,20", "--points", points.string()},
               out_dir_ / "mfr.png", 800, 500, "omega_rpm", "mfr_g_s");
  ASSERT_TRUE(d);
  const auto& [j, img, m] = *d;
  EXPECT_EQ(j["points"], 2);
  EXPECT_EQ(j["points_not_drawn"], 1);
  const auto model = feeder_model();
  ASSERT_EQ(j["curves"].size(), 2u);
  const std::uint32_t colours[] = {kCurve0, kCurve1};
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& c = j["curves"][i];
    const double u = c["u_mm_s"];
    EXPECT_NEAR(c["omega_knee_rpm"].get<double>(), model.omega_knee_rpm(u, 3.0), 1e-9);
    EXPECT_NEAR(c["omega_jam_rpm"].get<double>(), model.omega_jam_rpm(u, 3.0), 1e-9);
    const double knee = c["omega_knee_rpm"];
    const double jam = c["omega_jam_rpm"];
    ASSERT_LT(jam, m.x_max);
    // On the curve between the flat part and the jam speed, and at omega 0.
    for (const double omega : {0.25 * knee, 0.5 * (knee + jam)}) {
      EXPECT_GT(share(img, m.px_x(omega), m.px_y(model.mfr_g_s({u, omega, 3.0})), 2, colours[i]), 0)
          << "U " << u << " at omega " << omega;
    }
    EXPECT_EQ(
        share(img, m.px_x(0.5 * (knee + jam)), m.px_y(model.mfr_g_s({u, 0.5 * (knee + jam), 3.0})) - 25, 2, colours[i]),
        0)
        << "U " << u << ": nothing of the curve 25 px above it";
    // Past the jam speed the curve stops.
    const double past = jam + 0.5 * (m.x_max - jam);
    EXPECT_EQ(share(img, m.px_x(past), m.px_y(model.mfr_g_s({u, past, 3.0})), 3, colours[i]), 0) << "U " << u;
    // The marks sit on the model's knee and jam speed.
    EXPECT_GE(share(img, m.px_x(knee), m.px_y(model.mfr_g_s({u, knee, 3.0})), 1, kKneeMark), 5) << "U " << u;
    EXPECT_GE(share(img, m.px_x(jam), m.px_y(model.mfr_g_s({u, jam, 3.0})), 1, kJamMark), 5) << "U " << u;
  }
  // Each point in its curve's colour (a free point: a disc).
  EXPECT_GE(share(img, m.px_x(30), m.px_y(0.7), 1, kCurve0), 9);
  EXPECT_GE(share(img, m.px_x(60), m.px_y(1.3), 1, kCurve1), 9);
}

TEST_F(ModelFigures, CurvesDefaultToTheUsOfThePoints) {
  const auto points =
      write_points("u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n20,60,3,1.3,0\n5,30,3,0.3,0\n20,90,3,1.8,0\n");
  const auto j = draw({"curves", "--powder", "A", "--gap-mm", "3", "--points", points.string()}, out_dir_ / "m.png");
  ASSERT_EQ(j["curves"].size(), 2u);
  EXPECT_EQ(j["curves"][0]["u_mm_s"], 20.0);
  EXPECT_EQ(j["curves"][1]["u_mm_s"], 5.0);
  EXPECT_EQ(j["points"], 3);
}

TEST_F(ModelFigures, OptionsOfTheProgramGoBeforeOrAfterTheSubcommand) {
  const std::string out = (out_dir_ / "map.png").string();
  const auto after =
      model({"map", "--powder", "A", "--gap-mm", "3", "--out", out, "--config", config().string(), "--json"});
  ASSERT_EQ(after.exit_code, 0) << after.err;
  const auto before =
      model({"--json", "--config", config().string(), "map", "--powder", "A", "--gap-mm", "3", "--out", out});
  ASSERT_EQ(before.exit_code, 0) << before.err;
  EXPECT_EQ(nlohmann::json::parse(after.out), nlohmann::json::parse(before.out));
  const auto text = model({"curves", "--u-mm-s", "10", "--out", out, "--config", config().string()});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("jam speed"), std::string::npos) << text.out;
}

TEST_F(ModelFigures, BadArgumentsExitTwoNamingTheOptionAndWriteNothing) {
  const std::string out = (out_dir_ / "out.png").string();
  const auto bad_header = write_points("u_mm_s,omega_rpm\n1,2\n");
  const fs::path bad_row = dir_ / "bad-row.csv";
  std::ofstream(bad_row) << "u_mm_s,omega_rpm,gap_mm,jammed\n10,5000,3,0\n";
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  const std::vector<Case> cases{
      {{"map", "--gap-mm", "0.5"}, "--gap-mm: 0.5 mm must exceed the particle size"},
      {{"map", "--powder", "Z"}, "--powder: powder 'Z'"},
      {{"map", "--width-px", "10"}, "--width-px"},
      {{"map", "--width-px", "10"}, "400"},
      {{"map", "--height-px", "20000"}, "--height-px"},
      {{"map", "--points", (dir_ / "none.csv").string()}, "--points: " + (dir_ / "none.csv").string()},
      {{"map", "--points", bad_header.string()}, "--points: " + bad_header.string() + ": header 'u_mm_s,omega_rpm'"},
      {{"map", "--points", bad_row.string()}, "--points: " + bad_row.string() + ":2: omega_rpm"},
      {{"curves", "--u-mm-s", "10,-5"}, "--u-mm-s: -5 mm/s must be > 0 and at most 1000"},
      {{"curves", "--u-mm-s", "0"}, "--u-mm-s: 0 mm/s"},
      {{"curves", "--u-mm-s", "fast"}, "--u-mm-s"},
      {{"curves"}, "--u-mm-s: no traverse speed to draw"},
  };
  for (const auto& c : cases) {
    std::ofstream(out) << "old";
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--config", config().string(), "--out", out});
    const auto r = model(args);
    EXPECT_EQ(r.exit_code, 2) << c.needle << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << "want: " << c.needle << "\ngot:  " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    std::stringstream kept;
    kept << std::ifstream(out).rdbuf();
    EXPECT_EQ(kept.str(), "old") << c.needle << ": a failed run leaves the previous picture alone";
    EXPECT_EQ(listing(), std::set<std::string>{"out.png"}) << c.needle << ": no temporary file left behind";
  }
  // The format comes from --out's extension; a directory that is not there cannot be written.
  for (const auto& [target, needle] :
       {std::pair{(out_dir_ / "map.jpg").string(),
                  std::string("--out: ") + (out_dir_ / "map.jpg").string() +
                      ": the format comes from the extension, one of .png, .svg, .pdf"},
        std::pair{(out_dir_ / "no-such-dir" / "map.svg").string(), std::string("--out: cannot write")}}) {
    const auto r = model({"map", "--config", config().string(), "--out", target});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << "want: " << needle << "\ngot:  " << r.err;
    EXPECT_EQ(listing(), std::set<std::string>{"out.png"}) << target;
  }
}

}  // namespace
