// The feeder model as pictures (afsd-model map and curves): the operating map, the omega-U plane at
// one gap with the jam region, the daemon's margin line, the knee line, MFR contours and the drive
// limits; and the MFR curves, MFR against omega for each U with the knee and the jam speed marked
// (the layout of the paper's Figs. 15-18). Measured or DEM points go on top of either. Every line,
// region and classification comes from models/feeder/feeder_model.hpp; this file only places them.
//
// Layout is fixed when a figure is built (text measured on an image surface), so placement() is
// exact for whatever format is written: a value v on an axis lies at
//   x_px = left + (v - x.min) / (x.max - x.min) * (right - left)
//   y_px = bottom - (v - y.min) / (y.max - y.min) * (bottom - top)
// pixels from the image's top left corner (edges of pixels; pixel (i, j) covers i .. i + 1).
#pragma once

#include <cairo.h>

#include <optional>
#include <string>
#include <vector>

#include "models/feeder/feeder_model.hpp"
#include "tools/plot/canvas.hpp"

namespace afsd::plot {

// The figures' colours (0xRRGGBB), as their legends show them.
inline constexpr unsigned kJamFillHex = 0xf7d4d0;      // the jam region, RF > RF_crit
inline constexpr unsigned kJamBoundaryHex = 0xd62728;  // omega_jam(U); the jam speed mark of a curve
inline constexpr unsigned kMarginLineHex = 0xff7f0e;   // (1 - jam_margin_fraction) * omega_jam(U)
inline constexpr unsigned kKneeLineHex = 0x2ca02c;     // omega_c(U)
inline constexpr unsigned kContourHex = 0x17becf;      // MFR contours
inline constexpr unsigned kDriveLimitHex = 0x555555;   // omega_max_rpm, u_max_mm_s (dashed)
inline constexpr unsigned kFreePointHex = 0x1f77b4;    // a point that flowed (disc)
inline constexpr unsigned kJammedPointHex = 0x5a1010;  // a point that jammed (square)
inline constexpr unsigned kWrongSideHex = 0xcc00cc;    // ring around a point the model puts on the other side
inline constexpr unsigned kKneeMarkHex = 0x000000;     // a curve's knee (diamond)

// A measured or simulated point at the figure's gap.
struct ObservedPoint {
  double u_mm_s = 0.0;
  double omega_rpm = 0.0;
  std::optional<double> mfr_g_s;  // none from a jam observations file
  bool jammed = false;
};

// What the daemon holds the rig to (the config's control section).
struct DriveLimits {
  double jam_margin_fraction;  // omega_cmd <= (1 - margin) * omega_jam
  double omega_max_rpm;
  double u_max_mm_s;
};

struct FigureInput {
  feeder::FeederModel model;
  std::string powder_name;
  double gap_mm;
  DriveLimits limits;
  std::vector<ObservedPoint> points;
  int width_px;
  int height_px;
};

// One linear axis of the picture: the quantity it carries (a units-in-the-name key) and its range.
struct AxisPlacement {
  std::string quantity;
  double min;
  double max;
};

// Where the picture puts values (see the top of this file).
struct Placement {
  Rect plot_area_px;
  AxisPlacement x;
  AxisPlacement y;
};

// The model's verdict on a point disagrees with what was observed there.
bool on_wrong_side(const feeder::FeederModel& model, double gap_mm, const ObservedPoint& p);

// The omega-U plane: x is U (u_mm_s), y is omega (omega_rpm), both from 0.
class OperatingMap {
 public:
  explicit OperatingMap(FigureInput input);

  const Placement& placement() const { return placement_; }
  const std::vector<double>& mfr_levels_g_s() const { return mfr_levels_g_s_; }
  std::size_t wrong_side_points() const;
  void draw(cairo_t* cr) const;

 private:
  std::vector<LegendEntry> legend() const;

  FigureInput in_;
  Frame frame_;
  Placement placement_;
  std::vector<double> mfr_levels_g_s_;
};

// One curve of MfrCurves: where the model puts its knee and its jam speed.
struct MfrCurve {
  double u_mm_s;
  double omega_knee_rpm;
  double mfr_knee_g_s;
  double omega_jam_rpm;
  double mfr_jam_g_s;
};

// MFR against omega: x is omega (omega_rpm), y is the mass flow rate (mfr_g_s), both from 0. Each
// curve runs from omega 0 to its jam speed; points with an MFR go on the curve of their U (points
// whose U is none of the curves', or without an MFR, are left to the caller to report).
class MfrCurves {
 public:
  MfrCurves(FigureInput input, const std::vector<double>& u_mm_s);

  const Placement& placement() const { return placement_; }
  const std::vector<MfrCurve>& curves() const { return curves_; }
  // The points on a curve: with an MFR and the U of one of the curves.
  std::size_t drawn_points() const;
  void draw(cairo_t* cr) const;

 private:
  std::vector<LegendEntry> legend() const;
  // The index of the curve a point belongs to, if any.
  std::optional<std::size_t> curve_of(const ObservedPoint& p) const;

  FigureInput in_;
  std::vector<MfrCurve> curves_;
  Frame frame_;
  Placement placement_;
};

// A point belongs to a figure's gap, or to a curve's U, when it is this close (a file written with
// fewer decimals than the command line).
inline constexpr double kSameGapToleranceMm = 0.005;
inline constexpr double kSameUToleranceMmS = 0.005;

}  // namespace afsd::plot
