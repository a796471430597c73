#include "tools/plot/feeder_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <utility>

namespace afsd::plot {

namespace {

using feeder::FeederModel;
using feeder::InversionStatus;

constexpr unsigned kContourLabelHex = 0x0e737c;  // the contour colour, darker: readable as text
constexpr unsigned kPointLegendHex = 0x7f7f7f;  // the curves' point markers in the legend (their colour is the curve's)
constexpr double kBoundaryWidthPx = 1.5;
constexpr double kMarginWidthPx = 3.0;  // wide enough that some pixels of it are fully covered at any angle
constexpr double kKneeWidthPx = 2.0;
constexpr double kContourWidthPx = 1.2;
constexpr double kCurveWidthPx = 2.5;
constexpr double kPointRadiusPx = 4.5;
constexpr double kWrongSideRadiusPx = 8.5;
constexpr double kWrongSideWidthPx = 2.5;
constexpr double kMarkHalfPx = 6.0;  // knee diamond and jam cross, centre to tip
constexpr double kContourFontPx = 11.0;
constexpr double kHeadroom = 1.1;   // axes reach this far past the largest value drawn
constexpr int kMaxSampleGrid = 60;  // the MFR maximum is searched on this grid of the free region
constexpr int kBisections = 40;     // halvings of a pixel column where a contour ends: far below a pixel

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

void dashed(cairo_t* cr, bool on) {
  static constexpr double kDashPx[] = {7.0, 4.0};
  cairo_set_dash(cr, on ? kDashPx : nullptr, on ? 2 : 0, 0.0);
}

void stroke_line(cairo_t* cr, unsigned hex, double width_px, double x0, double y0, double x1, double y1) {
  set_colour(cr, from_hex(hex));
  cairo_set_line_width(cr, width_px);
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1, y1);
  cairo_stroke(cr);
}

void square(cairo_t* cr, double x, double y, double half_px) {
  cairo_rectangle(cr, x - half_px, y - half_px, 2 * half_px, 2 * half_px);
}

void diamond(cairo_t* cr, double x, double y) {
  cairo_move_to(cr, x, y - kMarkHalfPx);
  cairo_line_to(cr, x + kMarkHalfPx, y);
  cairo_line_to(cr, x, y + kMarkHalfPx);
  cairo_line_to(cr, x - kMarkHalfPx, y);
  cairo_close_path(cr);
  cairo_fill(cr);
}

void cross(cairo_t* cr, double x, double y) {
  cairo_set_line_width(cr, 2.5);
  cairo_move_to(cr, x - kMarkHalfPx, y - kMarkHalfPx);
  cairo_line_to(cr, x + kMarkHalfPx, y + kMarkHalfPx);
  cairo_move_to(cr, x - kMarkHalfPx, y + kMarkHalfPx);
  cairo_line_to(cr, x + kMarkHalfPx, y - kMarkHalfPx);
  cairo_stroke(cr);
}

void ring(cairo_t* cr, double x, double y) {
  set_colour(cr, from_hex(kWrongSideHex));
  cairo_set_line_width(cr, kWrongSideWidthPx);
  cairo_new_sub_path(cr);
  cairo_arc(cr, x, y, kWrongSideRadiusPx, 0.0, 2.0 * std::numbers::pi);
  cairo_stroke(cr);
}

// A free point is a disc, a jammed one a square: told apart without colour.
void observed_marker(cairo_t* cr, double x, double y, bool jammed, const Rgb& colour, bool open) {
  set_colour(cr, colour);
  if (jammed) {
    square(cr, x, y, kPointRadiusPx);
    if (open) {
      cairo_set_line_width(cr, 2.0);
      cairo_stroke(cr);
    } else {
      cairo_fill(cr);
    }
  } else {
    marker(cr, x, y, kPointRadiusPx);
  }
}

// A line of the plot in the legend.
LegendEntry line_entry(std::string label, unsigned hex, double width_px, bool is_dashed = false) {
  return {std::move(label), [=](cairo_t* cr, double x, double y) {
            dashed(cr, is_dashed);
            stroke_line(cr, hex, width_px, x, y, x + kSwatchPx, y);
          }};
}

// The value of the axis at a horizontal pixel position of the frame.
double value_at_px_x(const Frame& f, double px) {
  return f.x.lo + (px - f.area.x0) / (f.area.x1 - f.area.x0) * (f.x.hi - f.x.lo);
}

// A function of the x value sampled at every pixel column of the frame up to x_max, as a path
// (clipping to the frame is the caller's); join: go on from the current point instead of starting
// a new line.
void path_of(cairo_t* cr, const Frame& f, const std::function<double(double)>& y_of_x, double x_max,
             bool join = false) {
  bool first = !join;
  for (double px = f.area.x0; px <= f.area.x1; px += 1.0) {
    const double x = std::min(value_at_px_x(f, px), x_max);
    const double y = f.px_y(y_of_x(x));
    first ? cairo_move_to(cr, f.px_x(x), y) : cairo_line_to(cr, f.px_x(x), y);
    first = false;
    if (x >= x_max) break;
  }
}

// The frame's axes and plot area for a legend on the right, with text measured off-screen.
Frame layout(const FigureInput& in, Axis x, Axis y, const std::vector<LegendEntry>& legend, bool with_title) {
  const MeasuringContext measure;
  const Size size = legend_size(measure.get(), legend);
  const Rect area = plot_area(measure.get(), y, in.width_px, in.height_px, with_title, true, size.width + 3 * kGapPx);
  return {area, std::move(x), std::move(y)};
}

Placement placement_of(const Frame& f, const char* x_quantity, const char* y_quantity) {
  return {f.area, {x_quantity, f.x.lo, f.x.hi}, {y_quantity, f.y.lo, f.y.hi}};
}

std::string title_of(const FigureInput& in, const char* what) {
  return std::string(what) + ": powder " + in.powder_name + ", gap " + number_text(in.gap_mm) + " mm, RF_crit " +
         number_text(in.model.powder().rf_crit);
}

}  // namespace

bool on_wrong_side(const FeederModel& model, double gap_mm, const ObservedPoint& p) {
  return model.evaluate({p.u_mm_s, p.omega_rpm, gap_mm}).jammed != p.jammed;
}

// ---- the operating map ---------------------------------------------------------------------------

OperatingMap::OperatingMap(FigureInput input) : in_(std::move(input)) {
  double u_hi = in_.limits.u_max_mm_s;
  double omega_hi = in_.limits.omega_max_rpm;
  for (const auto& p : in_.points) {
    u_hi = std::max(u_hi, p.u_mm_s);
    omega_hi = std::max(omega_hi, p.omega_rpm);
  }
  const Axis x = linear_axis(0.0, kHeadroom * u_hi, 0.0);
  const Axis y = linear_axis(0.0, kHeadroom * omega_hi, 0.0);

  // Contour levels: 1-2-5 steps up to the largest MFR the model gives below the jam boundary in view.
  const FeederModel& m = in_.model;
  double mfr_hi = 0.0;
  for (int i = 0; i <= kMaxSampleGrid; ++i) {
    for (int j = 0; j <= kMaxSampleGrid; ++j) {
      const feeder::OperatingPoint op{x.hi * i / kMaxSampleGrid, y.hi * j / kMaxSampleGrid, in_.gap_mm};
      const auto e = m.evaluate(op);
      if (!e.jammed) mfr_hi = std::max(mfr_hi, e.mfr_g_s);
    }
  }
  if (mfr_hi > 0.0) {
    for (const double level : linear_axis(0.0, mfr_hi, 0.0).ticks) {
      if (level > 0.0 && level < mfr_hi) mfr_levels_g_s_.push_back(level);
    }
  }
  frame_ = layout(in_, x, y, legend(), true);
  placement_ = placement_of(frame_, "u_mm_s", "omega_rpm");
}

std::size_t OperatingMap::wrong_side_points() const {
  return static_cast<std::size_t>(std::count_if(in_.points.begin(), in_.points.end(), [&](const ObservedPoint& p) {
    return on_wrong_side(in_.model, in_.gap_mm, p);
  }));
}

std::vector<LegendEntry> OperatingMap::legend() const {
  char margin[64];
  std::snprintf(margin, sizeof margin, "margin line %g·ω_jam", 1.0 - in_.limits.jam_margin_fraction);
  std::vector<LegendEntry> entries{
      {"jam region, RF > RF_crit",
       [](cairo_t* cr, double x, double y) {
         set_colour(cr, from_hex(kJamFillHex));
         cairo_rectangle(cr, x, y - 5.0, kSwatchPx, 10.0);
         cairo_fill(cr);
       }},
      line_entry("jam boundary ω_jam(U)", kJamBoundaryHex, kBoundaryWidthPx),
      line_entry(margin, kMarginLineHex, kMarginWidthPx),
      line_entry("knee ω_c(U)", kKneeLineHex, kKneeWidthPx),
      line_entry("MFR contour, g/s", kContourHex, kContourWidthPx),
      line_entry("drive limits", kDriveLimitHex, kLineWidthPx, true),
  };
  if (!in_.points.empty()) {
    auto point = [](bool jammed) {
      return [jammed](cairo_t* cr, double x, double y) {
        observed_marker(cr, x + 0.5 * kSwatchPx, y, jammed, from_hex(jammed ? kJammedPointHex : kFreePointHex), false);
      };
    };
    entries.push_back({"point, flowed", point(false)});
    entries.push_back({"point, jammed", point(true)});
    entries.push_back(
        {"model says otherwise", [](cairo_t* cr, double x, double y) { ring(cr, x + 0.5 * kSwatchPx, y); }});
  }
  return entries;
}

void OperatingMap::draw(cairo_t* cr) const {
  const Frame& f = frame_;
  const FeederModel& m = in_.model;
  const double gap = in_.gap_mm;
  auto omega_jam = [&](double u) { return m.omega_jam_rpm(u, gap); };

  // RF > RF_crit is omega above omega_jam(U) (the model's closed form): fill from the boundary up.
  f.clip(cr);
  cairo_move_to(cr, f.area.x0, f.area.y0 - 1.0);
  path_of(cr, f, omega_jam, f.x.hi, true);
  cairo_line_to(cr, f.area.x1, f.area.y0 - 1.0);
  cairo_close_path(cr);
  set_colour(cr, from_hex(kJamFillHex));
  cairo_fill(cr);
  cairo_restore(cr);
  f.draw_grid_and_ticks(cr);

  f.clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  // MFR contours below the boundary: omega(U) of each level is the model's inversion with the jam
  // speed as the limit; where the inversion stops (drag-out floor, jam boundary, U = 0) the end is
  // found by bisection, so a line reaches the axis or the boundary instead of stopping a pixel short.
  for (const double level : mfr_levels_g_s_) {
    auto solve = [&](double u) -> std::optional<double> {
      const auto inv = m.invert(level, u, gap, omega_jam(u));
      if (inv.status != InversionStatus::kOk) return std::nullopt;
      return inv.omega_rpm;
    };
    std::vector<std::vector<std::pair<double, double>>> runs(1);  // (U, omega)
    double prev_u = 0.0;
    bool prev_ok = false;
    for (double px = f.area.x0; px <= f.area.x1; px += 1.0) {
      const double u = value_at_px_x(f, px);
      const auto omega = solve(u);
      if (px > f.area.x0 && omega.has_value() != prev_ok) {
        double ok_u = prev_ok ? prev_u : u;
        double other_u = prev_ok ? u : prev_u;
        for (int i = 0; i < kBisections; ++i) {
          const double mid = 0.5 * (ok_u + other_u);
          (solve(mid) ? ok_u : other_u) = mid;
        }
        if (!prev_ok && !runs.back().empty()) runs.emplace_back();
        runs.back().emplace_back(ok_u, *solve(ok_u));
      }
      if (omega) runs.back().emplace_back(u, *omega);
      prev_u = u;
      prev_ok = omega.has_value();
    }
    set_colour(cr, from_hex(kContourHex));
    cairo_set_line_width(cr, kContourWidthPx);
    std::vector<std::pair<double, double>> visible_px;
    for (const auto& run : runs) {
      for (std::size_t i = 0; i < run.size(); ++i) {
        const double x = f.px_x(run[i].first);
        const double y = f.px_y(run[i].second);
        i == 0 ? cairo_move_to(cr, x, y) : cairo_line_to(cr, x, y);
        if (f.area.contains(x, y) && y > f.area.y0 + kContourFontPx && y < f.area.y1 - kContourFontPx) {
          visible_px.emplace_back(x, y);
        }
      }
    }
    cairo_stroke(cr);
    if (!visible_px.empty()) {
      const auto [x, y] = visible_px[visible_px.size() / 2];
      const std::string label = number_text(level) + " g/s";
      const double w = text_width(cr, label, kContourFontPx) + 4.0;
      cairo_rectangle(cr, x - 0.5 * w, y - 0.5 * kContourFontPx - 1.0, w, kContourFontPx + 2.0);
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_fill(cr);
      set_colour(cr, from_hex(kContourLabelHex));
      text(cr, label, x, y, kContourFontPx, 0.5, 0.5);
    }
  }

  // The knee, the boundary and the margin line the daemon holds omega under.
  cairo_new_path(cr);
  path_of(
      cr, f, [&](double u) { return m.omega_knee_rpm(u, gap); }, f.x.hi);
  set_colour(cr, from_hex(kKneeLineHex));
  cairo_set_line_width(cr, kKneeWidthPx);
  cairo_stroke(cr);
  path_of(cr, f, omega_jam, f.x.hi);
  set_colour(cr, from_hex(kJamBoundaryHex));
  cairo_set_line_width(cr, kBoundaryWidthPx);
  cairo_stroke(cr);
  path_of(
      cr, f, [&](double u) { return (1.0 - in_.limits.jam_margin_fraction) * omega_jam(u); }, f.x.hi);
  set_colour(cr, from_hex(kMarginLineHex));
  cairo_set_line_width(cr, kMarginWidthPx);
  cairo_stroke(cr);

  // Drive limits, dashed, with their values.
  const double omega_max_px = f.px_y(in_.limits.omega_max_rpm);
  const double u_max_px = f.px_x(in_.limits.u_max_mm_s);
  dashed(cr, true);
  stroke_line(cr, kDriveLimitHex, kLineWidthPx, f.area.x0, omega_max_px, f.area.x1, omega_max_px);
  stroke_line(cr, kDriveLimitHex, kLineWidthPx, u_max_px, f.area.y0, u_max_px, f.area.y1);
  dashed(cr, false);
  text(cr, "ω_max " + number_text(in_.limits.omega_max_rpm) + " rpm", f.area.x1 - kGapPx, omega_max_px - 2.0,
       kTickFontPx, 1.0, 1.0);
  text(cr, "U_max " + number_text(in_.limits.u_max_mm_s) + " mm/s", u_max_px - kGapPx, f.area.y1 - kGapPx, kTickFontPx,
       1.0, 1.0);

  // Points on top; a ring around each one the model puts on the other side of the boundary.
  for (const auto& p : in_.points) {
    const double x = f.px_x(p.u_mm_s);
    const double y = f.px_y(p.omega_rpm);
    observed_marker(cr, x, y, p.jammed, from_hex(p.jammed ? kJammedPointHex : kFreePointHex), false);
    if (on_wrong_side(m, gap, p)) ring(cr, x, y);
  }
  cairo_restore(cr);

  f.draw_border(cr);
  f.draw_labels(cr, in_.height_px, title_of(in_, "Operating map"), "traverse speed U (mm/s)", "screw speed ω (rpm)");
  draw_legend(cr, f.area.x1 + 2 * kGapPx, f.area.y0, legend());
}

// ---- the MFR curves ------------------------------------------------------------------------------

MfrCurves::MfrCurves(FigureInput input, const std::vector<double>& u_mm_s) : in_(std::move(input)) {
  const FeederModel& m = in_.model;
  const double gap = in_.gap_mm;
  double omega_hi = in_.limits.omega_max_rpm;
  double mfr_hi = 0.0;
  for (const double u : u_mm_s) {
    MfrCurve c{u, m.omega_knee_rpm(u, gap), 0.0, m.omega_jam_rpm(u, gap), 0.0};
    c.mfr_knee_g_s = m.mfr_g_s({u, c.omega_knee_rpm, gap});
    c.mfr_jam_g_s = m.mfr_g_s({u, c.omega_jam_rpm, gap});
    omega_hi = std::max(omega_hi, c.omega_jam_rpm);
    mfr_hi = std::max(mfr_hi, c.mfr_jam_g_s);
    curves_.push_back(c);
  }
  for (const auto& p : in_.points) {
    if (!p.mfr_g_s || !curve_of(p)) continue;
    omega_hi = std::max(omega_hi, p.omega_rpm);
    mfr_hi = std::max(mfr_hi, *p.mfr_g_s);
  }
  const Axis x = linear_axis(0.0, kHeadroom * omega_hi, 0.0);
  const Axis y = linear_axis(0.0, kHeadroom * std::max(mfr_hi, 1e-3), 0.0);
  frame_ = layout(in_, x, y, legend(), true);
  placement_ = placement_of(frame_, "omega_rpm", "mfr_g_s");
}

std::optional<std::size_t> MfrCurves::curve_of(const ObservedPoint& p) const {
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    if (std::abs(curves_[i].u_mm_s - p.u_mm_s) <= kSameUToleranceMmS) return i;
  }
  return std::nullopt;
}

std::size_t MfrCurves::drawn_points() const {
  return static_cast<std::size_t>(std::count_if(in_.points.begin(), in_.points.end(),
                                                [&](const ObservedPoint& p) { return p.mfr_g_s && curve_of(p); }));
}

std::vector<LegendEntry> MfrCurves::legend() const {
  std::vector<LegendEntry> entries;
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    const Rgb c = kPalette[i % kPalette.size()];
    entries.push_back({"U " + number_text(curves_[i].u_mm_s) + " mm/s", [c](cairo_t* cr, double x, double y) {
                         set_colour(cr, c);
                         cairo_set_line_width(cr, kCurveWidthPx);
                         cairo_move_to(cr, x, y);
                         cairo_line_to(cr, x + kSwatchPx, y);
                         cairo_stroke(cr);
                       }});
  }
  entries.push_back({"knee ω_c", [](cairo_t* cr, double x, double y) {
                       set_colour(cr, from_hex(kKneeMarkHex));
                       diamond(cr, x + 0.5 * kSwatchPx, y);
                     }});
  entries.push_back({"jam speed ω_jam", [](cairo_t* cr, double x, double y) {
                       set_colour(cr, from_hex(kJamBoundaryHex));
                       cross(cr, x + 0.5 * kSwatchPx, y);
                     }});
  entries.push_back(line_entry("drive limit ω_max", kDriveLimitHex, kLineWidthPx, true));
  if (drawn_points() > 0) {
    entries.push_back({"point, flowed", [](cairo_t* cr, double x, double y) {
                         observed_marker(cr, x + 0.5 * kSwatchPx, y, false, from_hex(kPointLegendHex), false);
                       }});
    entries.push_back({"point, jammed", [](cairo_t* cr, double x, double y) {
                         observed_marker(cr, x + 0.5 * kSwatchPx, y, true, from_hex(kPointLegendHex), true);
                       }});
  }
  return entries;
}

void MfrCurves::draw(cairo_t* cr) const {
  const Frame& f = frame_;
  const FeederModel& m = in_.model;
  const double gap = in_.gap_mm;
  f.draw_grid_and_ticks(cr);
  f.clip(cr);
  const double omega_max_px = f.px_x(in_.limits.omega_max_rpm);
  dashed(cr, true);
  stroke_line(cr, kDriveLimitHex, kLineWidthPx, omega_max_px, f.area.y0, omega_max_px, f.area.y1);
  dashed(cr, false);

  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (std::size_t i = 0; i < curves_.size(); ++i) {
    const MfrCurve& c = curves_[i];
    // The model's MFR from omega 0 up to the jam speed; past it the feeder jams and there is no flow to draw.
    path_of(
        cr, f,
        [&](double omega) {
          return m.mfr_g_s({c.u_mm_s, omega, gap});
        },
        c.omega_jam_rpm);
    set_colour(cr, kPalette[i % kPalette.size()]);
    cairo_set_line_width(cr, kCurveWidthPx);
    cairo_stroke(cr);
  }
  for (const auto& p : in_.points) {
    const auto curve = curve_of(p);
    if (!p.mfr_g_s || !curve) continue;
    observed_marker(cr, f.px_x(p.omega_rpm), f.px_y(*p.mfr_g_s), p.jammed, kPalette[*curve % kPalette.size()], true);
  }
  for (const MfrCurve& c : curves_) {
    if (c.omega_knee_rpm <= c.omega_jam_rpm) {
      set_colour(cr, from_hex(kKneeMarkHex));
      diamond(cr, f.px_x(c.omega_knee_rpm), f.px_y(c.mfr_knee_g_s));
    }
    set_colour(cr, from_hex(kJamBoundaryHex));
    cross(cr, f.px_x(c.omega_jam_rpm), f.px_y(c.mfr_jam_g_s));
  }
  cairo_restore(cr);

  f.draw_border(cr);
  f.draw_labels(cr, in_.height_px, title_of(in_, "MFR against screw speed"), "screw speed ω (rpm)",
                "mass flow rate MFR (g/s)");
  draw_legend(cr, f.area.x1 + 2 * kGapPx, f.area.y0, legend());
}

}  // namespace afsd::plot
