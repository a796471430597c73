// afsd-plot: CSV columns to a PNG chart (axes with 1-2-5 ticks, grid, legend, markers and/or
// lines, optional log y axis and reference lines), for the validation plots in docs/.
#include <cairo.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/csv_table.hpp"

namespace {

// A bad argument or input: reported as one line naming it, exit code 2, nothing written.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string csv_path;
  std::string x_column;
  std::vector<std::string> y_columns;
  std::string group_column;
  std::string title;
  std::string xlabel;
  std::string ylabel;
  bool log_y = false;
  std::vector<std::string> hlines;
  int width_px = 800;
  int height_px = 500;
  std::string out_path;
  bool points = false;
  bool lines = false;
};

// ---- CSV ----------------------------------------------------------------------------------------

// The file through the one CSV reader (config/csv_table.hpp); its errors are ConfigErrors naming
// FILE:LINE: column. Any header: the options name the columns.
afsd::config::CsvTable read_table(const std::string& path) {
  afsd::config::CsvTable t = afsd::config::CsvTable::read(path, "CSV file");
  if (t.rows().empty()) throw UsageError(path + ": no data rows after the header");
  return t;
}

std::size_t column(const afsd::config::CsvTable& t, const std::string& name, const char* option) {
  if (const auto c = t.find_column(name)) return *c;
  std::string known;
  for (const auto& h : t.header()) known += (known.empty() ? "" : ", ") + h;
  throw UsageError(std::string(option) + ": no column '" + name + "' in " + t.file() + "; columns: " + known);
}

// ---- data ---------------------------------------------------------------------------------------

struct Point {
  double x;
  double y;
};

struct Series {
  std::string name;           // legend entry
  std::vector<Point> points;  // file order: lines join them as the rows come
};

struct RefLine {
  double y;
  std::string label;
};

std::vector<Series> build_series(const afsd::config::CsvTable& t, const Options& opt) {
  const std::size_t x_col = column(t, opt.x_column, "--x");
  std::vector<std::size_t> y_cols;
  for (const auto& y : opt.y_columns) y_cols.push_back(column(t, y, "--y"));
  const bool grouped = !opt.group_column.empty();
  const std::size_t group_col = grouped ? column(t, opt.group_column, "--group") : 0;

  // Groups in order of first appearance, so colours follow the file.
  std::vector<std::string> groups;
  for (const auto& row : t.rows()) {
    const std::string g = grouped ? row.fields[group_col] : "";
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  std::vector<Series> series;
  for (std::size_t yi = 0; yi < y_cols.size(); ++yi) {
    for (const auto& g : groups) {
      std::string name = grouped ? opt.group_column + "=" + g : opt.y_columns[yi];
      if (grouped && y_cols.size() > 1) name = opt.y_columns[yi] + ", " + name;
      series.push_back({name, {}});
    }
  }
  for (const auto& row : t.rows()) {
    const double x = t.number(row, x_col);
    const auto g = std::find(groups.begin(), groups.end(), grouped ? row.fields[group_col] : "") - groups.begin();
    for (std::size_t yi = 0; yi < y_cols.size(); ++yi) {
      const double y = t.number(row, y_cols[yi]);
      if (opt.log_y && y <= 0.0) {
        throw t.error(row, y_cols[yi], row.fields[y_cols[yi]] + " is not > 0, which --log-y needs");
      }
      series[yi * groups.size() + static_cast<std::size_t>(g)].points.push_back({x, y});
    }
  }
  return series;
}

std::vector<RefLine> parse_hlines(const Options& opt) {
  std::vector<RefLine> refs;
  for (const auto& spec : opt.hlines) {
    const auto colon = spec.find(':');
    const std::string value = spec.substr(0, colon);
    RefLine r{0.0, colon == std::string::npos ? "" : spec.substr(colon + 1)};
    const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), r.y);
    if (value.empty() || ec != std::errc() || ptr != value.data() + value.size() || !std::isfinite(r.y)) {
      throw UsageError("--hline: '" + spec + "' must be VALUE or VALUE:LABEL with a number VALUE");
    }
    if (opt.log_y && r.y <= 0.0) throw UsageError("--hline: " + value + " is not > 0, which --log-y needs");
    refs.push_back(r);
  }
  return refs;
}

// ---- axes ---------------------------------------------------------------------------------------

struct Axis {
  double lo;
  double hi;
  bool log;
  std::vector<double> ticks;
  double step;  // linear tick spacing; sets the label decimals

  double fraction(double v) const {
    return log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
  }
};

// Room around the data so markers at the extremes are not cut by the frame.
constexpr double kPadFraction = 0.04;
constexpr int kTargetTicks = 6;

Axis linear_axis(double lo, double hi) {
  if (lo == hi) {
    const double half = 0.5 * std::max(std::abs(lo), 1.0);
    lo -= half;
    hi += half;
  }
  const double pad = kPadFraction * (hi - lo);
  Axis a{lo - pad, hi + pad, false, {}, 0.0};
  // The {1, 2, 5} x 10^k step nearest (on a log scale) to the one that gives kTargetTicks ticks.
  const double raw = (a.hi - a.lo) / kTargetTicks;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  const double mantissa = raw / decade;
  a.step = decade * (mantissa < 1.5 ? 1.0 : mantissa < 3.0 ? 2.0 : mantissa < 7.0 ? 5.0 : 10.0);
  for (double k = std::ceil(a.lo / a.step); k * a.step <= a.hi; ++k) {
    a.ticks.push_back(std::abs(k) < 0.5 ? 0.0 : k * a.step);  // an exact zero: no "-0"
  }
  return a;
}

Axis log_axis(double lo, double hi) {
  if (lo == hi) {
    lo /= std::sqrt(10.0);
    hi *= std::sqrt(10.0);
  }
  const double pad = kPadFraction * (std::log10(hi) - std::log10(lo));
  Axis a{lo / std::pow(10.0, pad), hi * std::pow(10.0, pad), true, {}, 0.0};
  const int first = static_cast<int>(std::floor(std::log10(a.lo)));
  const int last = static_cast<int>(std::ceil(std::log10(a.hi)));
  const int decades = last - first;
  // 1-2-5 within a decade while that stays readable, else every n-th decade.
  const std::vector<double> mantissas = decades <= 3 ? std::vector<double>{1, 2, 5} : std::vector<double>{1};
  const int every = std::max(1, (decades + kTargetTicks) / (kTargetTicks + 1));
  for (int d = first; d <= last; d += every) {
    for (const double m : mantissas) {
      const double v = m * std::pow(10.0, d);
      if (v >= a.lo && v <= a.hi) a.ticks.push_back(v);
    }
  }
  return a;
}

std::string tick_label(const Axis& a, double v) {
  char text[32];
  if (a.log || std::abs(v) >= 1e6 || a.step < 1e-4) {
    std::snprintf(text, sizeof text, "%g", v);
  } else {
    const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(a.step) + 1e-9)));
    std::snprintf(text, sizeof text, "%.*f", decimals, v);
  }
  return text;
}

// ---- drawing ------------------------------------------------------------------------------------

struct Rgb {
  double r, g, b;
};

// Tableau 10: distinct under common colour blindness; the test reads the first two back.
constexpr std::array<Rgb, 10> kPalette{{{0x1f / 255.0, 0x77 / 255.0, 0xb4 / 255.0},
                                        {0xff / 255.0, 0x7f / 255.0, 0x0e / 255.0},
                                        {0x2c / 255.0, 0xa0 / 255.0, 0x2c / 255.0},
                                        {0xd6 / 255.0, 0x27 / 255.0, 0x28 / 255.0},
                                        {0x94 / 255.0, 0x67 / 255.0, 0xbd / 255.0},
                                        {0x8c / 255.0, 0x56 / 255.0, 0x4b / 255.0},
                                        {0xe3 / 255.0, 0x77 / 255.0, 0xc2 / 255.0},
                                        {0x7f / 255.0, 0x7f / 255.0, 0x7f / 255.0},
                                        {0xbc / 255.0, 0xbd / 255.0, 0x22 / 255.0},
                                        {0x17 / 255.0, 0xbe / 255.0, 0xcf / 255.0}}};
constexpr Rgb kRefLineColour{0.25, 0.25, 0.25};
constexpr double kGridGrey = 0.88;
constexpr double kTickFontPx = 12.0;
constexpr double kLabelFontPx = 13.0;
constexpr double kTitleFontPx = 16.0;
constexpr double kMarkerRadiusPx = 3.5;
constexpr double kLineWidthPx = 1.5;
constexpr double kGapPx = 6.0;

struct Rect {
  double x0, y0, x1, y1;
  bool contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

class Chart {
 public:
  Chart(const Options& opt, std::vector<Series> series, std::vector<RefLine> refs)
      : opt_(opt), series_(std::move(series)), refs_(std::move(refs)) {
    double x_lo = std::numeric_limits<double>::infinity();
    double x_hi = -x_lo;
    double y_lo = x_lo;
    double y_hi = -x_lo;
    for (const auto& s : series_) {
      for (const auto& p : s.points) {
        x_lo = std::min(x_lo, p.x);
        x_hi = std::max(x_hi, p.x);
        y_lo = std::min(y_lo, p.y);
        y_hi = std::max(y_hi, p.y);
      }
    }
    // Reference lines are part of the story (a threshold the data should stay under): keep them in view.
    for (const auto& r : refs_) {
      y_lo = std::min(y_lo, r.y);
      y_hi = std::max(y_hi, r.y);
    }
    x_ = linear_axis(x_lo, x_hi);
    y_ = opt.log_y ? log_axis(y_lo, y_hi) : linear_axis(y_lo, y_hi);
    draw_points_ = opt.points || !opt.lines;
    draw_lines_ = opt.lines || !opt.points;
  }

  cairo_surface_t* render() const {
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, opt_.width_px, opt_.height_px);
    cairo_t* cr = cairo_create(surface);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    const Rect area = plot_area(cr);
    draw_grid_and_ticks(cr, area);
    cairo_save(cr);
    cairo_rectangle(cr, area.x0, area.y0, area.x1 - area.x0, area.y1 - area.y0);
    cairo_clip(cr);
    draw_ref_lines(cr, area);  // under the data, so they never hide a point
    for (std::size_t i = 0; i < series_.size(); ++i) draw_series(cr, area, series_[i], kPalette[i % kPalette.size()]);
    cairo_restore(cr);
    draw_frame_and_labels(cr, area);
    if (series_.size() > 1 || !opt_.group_column.empty()) draw_legend(cr, area);
    cairo_destroy(cr);
    return surface;
  }

 private:
  static double text_width(cairo_t* cr, const std::string& s, double size_px) {
    cairo_set_font_size(cr, size_px);
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    return e.x_advance;
  }

  // Text anchored by fractions of its box: (0, 0) top left, (0.5, 0.5) centre, (1, 1) bottom right.
  static void text(cairo_t* cr, const std::string& s, double x, double y, double size_px, double ax, double ay) {
    cairo_set_font_size(cr, size_px);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    const double height = fe.ascent + fe.descent;
    cairo_move_to(cr, x - ax * text_width(cr, s, size_px), y - ay * height + fe.ascent);
    cairo_show_text(cr, s.c_str());
  }

  std::string ylabel() const {
    if (!opt_.ylabel.empty() || opt_.y_columns.size() != 1) return opt_.ylabel;
    return opt_.y_columns.front();  // one y column: its name is the honest default
  }
  std::string xlabel() const { return opt_.xlabel.empty() ? opt_.x_column : opt_.xlabel; }

  Rect plot_area(cairo_t* cr) const {
    double widest_tick_px = 0.0;
    for (const double t : y_.ticks) {
      widest_tick_px = std::max(widest_tick_px, text_width(cr, tick_label(y_, t), kTickFontPx));
    }
    const double left = kGapPx + (ylabel().empty() ? 0.0 : kLabelFontPx + 2 * kGapPx) + widest_tick_px + kGapPx;
    const double top = opt_.title.empty() ? 2 * kGapPx : kTitleFontPx + 3 * kGapPx;
    const double bottom = kTickFontPx + 2 * kGapPx + kLabelFontPx + 2 * kGapPx;
    const double right = 3 * kGapPx;
    return {std::round(left), std::round(top), std::round(opt_.width_px - right), std::round(opt_.height_px - bottom)};
  }

  double px_x(const Rect& a, double x) const { return a.x0 + x_.fraction(x) * (a.x1 - a.x0); }
  double px_y(const Rect& a, double y) const { return a.y1 - y_.fraction(y) * (a.y1 - a.y0); }

  void draw_grid_and_ticks(cairo_t* cr, const Rect& a) const {
    cairo_set_line_width(cr, 1.0);
    for (const double t : x_.ticks) {
      const double x = std::round(px_x(a, t)) + 0.5;  // pixel centre: crisp one-pixel lines
      cairo_set_source_rgb(cr, kGridGrey, kGridGrey, kGridGrey);
      cairo_move_to(cr, x, a.y0);
      cairo_line_to(cr, x, a.y1);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(cr, tick_label(x_, t), x, a.y1 + kGapPx, kTickFontPx, 0.5, 0.0);
    }
    for (const double t : y_.ticks) {
      const double y = std::round(px_y(a, t)) + 0.5;
      cairo_set_source_rgb(cr, kGridGrey, kGridGrey, kGridGrey);
      cairo_move_to(cr, a.x0, y);
      cairo_line_to(cr, a.x1, y);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(cr, tick_label(y_, t), a.x0 - kGapPx, y, kTickFontPx, 1.0, 0.5);
    }
  }

  void draw_ref_lines(cairo_t* cr, const Rect& a) const {
    const double dash_px[] = {6.0, 4.0};
    for (const auto& r : refs_) {
      // Two pixels wide on a pixel boundary: both rows fully covered, so the line reads crisp.
      const double y = std::round(px_y(a, r.y));
      cairo_set_source_rgb(cr, kRefLineColour.r, kRefLineColour.g, kRefLineColour.b);
      cairo_set_line_width(cr, 2.0);
      cairo_set_dash(cr, dash_px, 2, 0.0);
      cairo_move_to(cr, a.x0, y);
      cairo_line_to(cr, a.x1, y);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0.0);
      if (!r.label.empty()) text(cr, r.label, a.x1 - kGapPx, y - 2.0, kTickFontPx, 1.0, 1.0);
    }
  }

  void draw_series(cairo_t* cr, const Rect& a, const Series& s, const Rgb& c) const {
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    if (draw_lines_ && s.points.size() > 1) {
      cairo_set_line_width(cr, kLineWidthPx);
      cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
      cairo_move_to(cr, px_x(a, s.points.front().x), px_y(a, s.points.front().y));
      for (const auto& p : s.points) cairo_line_to(cr, px_x(a, p.x), px_y(a, p.y));
      cairo_stroke(cr);
    }
    if (draw_points_) {
      for (const auto& p : s.points) marker(cr, px_x(a, p.x), px_y(a, p.y));
    }
  }

  static void marker(cairo_t* cr, double x, double y) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, x, y, kMarkerRadiusPx, 0.0, 2.0 * std::numbers::pi);
    cairo_fill(cr);
  }

  void draw_frame_and_labels(cairo_t* cr, const Rect& a) const {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, a.x0 + 0.5, a.y0 + 0.5, a.x1 - a.x0 - 1.0, a.y1 - a.y0 - 1.0);
    cairo_stroke(cr);
    if (!opt_.title.empty()) {
      cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
      text(cr, opt_.title, 0.5 * (a.x0 + a.x1), kGapPx, kTitleFontPx, 0.5, 0.0);
      cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    }
    text(cr, xlabel(), 0.5 * (a.x0 + a.x1), opt_.height_px - kGapPx, kLabelFontPx, 0.5, 1.0);
    if (!ylabel().empty()) {
      cairo_save(cr);
      cairo_translate(cr, kGapPx, 0.5 * (a.y0 + a.y1));
      cairo_rotate(cr, -std::numbers::pi / 2.0);
      text(cr, ylabel(), 0.0, 0.0, kLabelFontPx, 0.5, 0.0);
      cairo_restore(cr);
    }
  }

  void draw_legend(cairo_t* cr, const Rect& a) const {
    const double swatch_px = 24.0;
    const double row_px = kTickFontPx + kGapPx;
    double widest_px = 0.0;
    for (const auto& s : series_) widest_px = std::max(widest_px, text_width(cr, s.name, kTickFontPx));
    const double w = 3 * kGapPx + swatch_px + widest_px;
    const double h = kGapPx + row_px * static_cast<double>(series_.size());
    // The corner that hides the fewest points, so the legend does not cover the data it explains.
    const std::array<Rect, 4> corners{{{a.x1 - kGapPx - w, a.y0 + kGapPx, a.x1 - kGapPx, a.y0 + kGapPx + h},
                                       {a.x0 + kGapPx, a.y0 + kGapPx, a.x0 + kGapPx + w, a.y0 + kGapPx + h},
                                       {a.x1 - kGapPx - w, a.y1 - kGapPx - h, a.x1 - kGapPx, a.y1 - kGapPx},
                                       {a.x0 + kGapPx, a.y1 - kGapPx - h, a.x0 + kGapPx + w, a.y1 - kGapPx}}};
    Rect box = corners[0];
    std::size_t fewest = std::numeric_limits<std::size_t>::max();
    for (const auto& c : corners) {
      std::size_t covered = 0;
      for (const auto& s : series_) {
        for (const auto& p : s.points) covered += c.contains(px_x(a, p.x), px_y(a, p.y)) ? 1 : 0;
      }
      if (covered < fewest) {
        fewest = covered;
        box = c;
      }
    }
    cairo_rectangle(cr, std::round(box.x0) + 0.5, std::round(box.y0) + 0.5, std::round(w), std::round(h));
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    for (std::size_t i = 0; i < series_.size(); ++i) {
      const Rgb& c = kPalette[i % kPalette.size()];
      const double y = box.y0 + kGapPx + row_px * (static_cast<double>(i) + 0.5);
      const double x = box.x0 + kGapPx;
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      if (draw_lines_) {
        cairo_set_line_width(cr, kLineWidthPx);
        cairo_move_to(cr, x, y);
        cairo_line_to(cr, x + swatch_px, y);
        cairo_stroke(cr);
      }
      if (draw_points_) marker(cr, x + 0.5 * swatch_px, y);
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(cr, series_[i].name, x + swatch_px + kGapPx, y, kTickFontPx, 0.0, 0.5);
    }
  }

  const Options& opt_;
  std::vector<Series> series_;
  std::vector<RefLine> refs_;
  Axis x_{};
  Axis y_{};
  bool draw_points_ = true;
  bool draw_lines_ = true;
};

// Written beside the target and renamed over it: a reader never sees half a PNG, and a failed
// run leaves whatever was there before.
void write_png(cairo_surface_t* surface, const std::string& out_path) {
  const std::string tmp_path = out_path + "." + std::to_string(::getpid()) + ".tmp";
  const cairo_status_t status = cairo_surface_write_to_png(surface, tmp_path.c_str());
  if (status != CAIRO_STATUS_SUCCESS) {
    std::remove(tmp_path.c_str());
    throw UsageError("--out: cannot write " + out_path + ": " + cairo_status_to_string(status));
  }
  std::error_code ec;
  std::filesystem::rename(tmp_path, out_path, ec);
  if (ec) {
    std::remove(tmp_path.c_str());
    throw UsageError("--out: cannot write " + out_path + ": " + ec.message());
  }
}

int run(const Options& opt) {
  const afsd::config::CsvTable table = read_table(opt.csv_path);
  const Chart chart(opt, build_series(table, opt), parse_hlines(opt));
  cairo_surface_t* surface = chart.render();
  try {
    write_png(surface, opt.out_path);
  } catch (...) {
    cairo_surface_destroy(surface);
    throw;
  }
  cairo_surface_destroy(surface);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"afsd-plot: CSV columns to a PNG chart"};
  Options opt;
  app.add_option("--csv", opt.csv_path, "input CSV with a header row")->required();
  app.add_option("--x", opt.x_column, "x column (numeric)")->required();
  app.add_option("--y", opt.y_columns, "y column(s), comma-separated; each one a series")->required()->delimiter(',');
  app.add_option("--group", opt.group_column, "column whose values split the rows into series (COLUMN=value)");
  app.add_option("--title", opt.title, "title above the plot");
  app.add_option("--xlabel", opt.xlabel, "x axis label; default: the x column");
  app.add_option("--ylabel", opt.ylabel, "y axis label; default: the y column when there is one");
  app.add_flag("--log-y", opt.log_y, "logarithmic y axis (every y must be > 0)");
  app.add_option("--hline", opt.hlines, "horizontal reference line VALUE[:LABEL]; repeatable")->take_all();
  app.add_option("--width-px", opt.width_px, "image width, pixels")
      ->capture_default_str()
      ->check(CLI::Range(200, 10000));
  app.add_option("--height-px", opt.height_px, "image height, pixels")
      ->capture_default_str()
      ->check(CLI::Range(150, 10000));
  app.add_option("--out", opt.out_path, "output PNG")->required();
  app.add_flag("--points", opt.points, "draw markers (default: markers and lines)");
  app.add_flag("--lines", opt.lines, "draw lines (default: markers and lines)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "afsd-plot: " << e.what() << "\n";
    return 2;
  }
  try {
    return run(opt);
  } catch (const UsageError& e) {
    std::cerr << "afsd-plot: " << e.what() << "\n";
    return 2;
  } catch (const afsd::config::ConfigError& e) {
    std::cerr << "afsd-plot: --csv: " << e.what() << "\n";
    return 2;
  }
}
