// afsd-plot: CSV columns to a PNG chart (axes with 1-2-5 ticks, grid, legend, markers and/or
// lines, optional log y axis and reference lines), for the validation plots in docs/.
#include <cairo.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/csv_table.hpp"
#include "tools/plot/axis.hpp"
#include "tools/plot/canvas.hpp"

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

// ---- drawing ------------------------------------------------------------------------------------

using afsd::plot::Axis;
using afsd::plot::kGapPx;
using afsd::plot::kLineWidthPx;
using afsd::plot::kPalette;
using afsd::plot::kSwatchPx;
using afsd::plot::Rect;
using afsd::plot::Rgb;

constexpr Rgb kRefLineColour{0.25, 0.25, 0.25};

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
    x_ = afsd::plot::linear_axis(x_lo, x_hi);
    y_ = opt.log_y ? afsd::plot::log_axis(y_lo, y_hi) : afsd::plot::linear_axis(y_lo, y_hi);
    draw_points_ = opt.points || !opt.lines;
    draw_lines_ = opt.lines || !opt.points;
  }

  void render(cairo_t* cr) const {
    const afsd::plot::Frame frame{
        afsd::plot::plot_area(cr, y_, opt_.width_px, opt_.height_px, !opt_.title.empty(), !ylabel().empty()), x_, y_};
    frame.draw_grid_and_ticks(cr);
    frame.clip(cr);
    draw_ref_lines(cr, frame);  // under the data, so they never hide a point
    for (std::size_t i = 0; i < series_.size(); ++i) draw_series(cr, frame, series_[i], kPalette[i % kPalette.size()]);
    cairo_restore(cr);
    frame.draw_border(cr);
    frame.draw_labels(cr, opt_.height_px, opt_.title, xlabel(), ylabel());
    if (series_.size() > 1 || !opt_.group_column.empty()) draw_legend(cr, frame);
  }

 private:
  std::string ylabel() const {
    if (!opt_.ylabel.empty() || opt_.y_columns.size() != 1) return opt_.ylabel;
    return opt_.y_columns.front();  // one y column: its name is the honest default
  }
  std::string xlabel() const { return opt_.xlabel.empty() ? opt_.x_column : opt_.xlabel; }

  void draw_ref_lines(cairo_t* cr, const afsd::plot::Frame& f) const {
    const double dash_px[] = {6.0, 4.0};
    for (const auto& r : refs_) {
      // Two pixels wide on a pixel boundary: both rows fully covered, so the line reads crisp.
      const double y = std::round(f.px_y(r.y));
      afsd::plot::set_colour(cr, kRefLineColour);
      cairo_set_line_width(cr, 2.0);
      cairo_set_dash(cr, dash_px, 2, 0.0);
      cairo_move_to(cr, f.area.x0, y);
      cairo_line_to(cr, f.area.x1, y);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0.0);
      if (!r.label.empty())
        afsd::plot::text(cr, r.label, f.area.x1 - kGapPx, y - 2.0, afsd::plot::kTickFontPx, 1.0, 1.0);
    }
  }

  void draw_series(cairo_t* cr, const afsd::plot::Frame& f, const Series& s, const Rgb& c) const {
    afsd::plot::set_colour(cr, c);
    if (draw_lines_ && s.points.size() > 1) {
      cairo_set_line_width(cr, kLineWidthPx);
      cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
      cairo_move_to(cr, f.px_x(s.points.front().x), f.px_y(s.points.front().y));
      for (const auto& p : s.points) cairo_line_to(cr, f.px_x(p.x), f.px_y(p.y));
      cairo_stroke(cr);
    }
    if (draw_points_) {
      for (const auto& p : s.points) afsd::plot::marker(cr, f.px_x(p.x), f.px_y(p.y));
    }
  }

  void draw_legend(cairo_t* cr, const afsd::plot::Frame& f) const {
    std::vector<afsd::plot::LegendEntry> entries;
    for (std::size_t i = 0; i < series_.size(); ++i) {
      const Rgb c = kPalette[i % kPalette.size()];
      entries.push_back({series_[i].name, [this, c](cairo_t* cr, double x, double y) {
                           afsd::plot::set_colour(cr, c);
                           if (draw_lines_) {
                             cairo_set_line_width(cr, kLineWidthPx);
                             cairo_move_to(cr, x, y);
                             cairo_line_to(cr, x + kSwatchPx, y);
                             cairo_stroke(cr);
                           }
                           if (draw_points_) afsd::plot::marker(cr, x + 0.5 * kSwatchPx, y);
                         }});
    }
    const afsd::plot::Size size = afsd::plot::legend_size(cr, entries);
    const Rect& a = f.area;
    const double w = size.width;
    const double h = size.height;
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
        for (const auto& p : s.points) covered += c.contains(f.px_x(p.x), f.px_y(p.y)) ? 1 : 0;
      }
      if (covered < fewest) {
        fewest = covered;
        box = c;
      }
    }
    afsd::plot::draw_legend(cr, box.x0, box.y0, entries);
  }

  const Options& opt_;
  std::vector<Series> series_;
  std::vector<RefLine> refs_;
  Axis x_{};
  Axis y_{};
  bool draw_points_ = true;
  bool draw_lines_ = true;
};

int run(const Options& opt) {
  const afsd::config::CsvTable table = read_table(opt.csv_path);
  const Chart chart(opt, build_series(table, opt), parse_hlines(opt));
  try {
    afsd::plot::write_picture(opt.out_path, afsd::plot::Format::kPng, opt.width_px, opt.height_px,
                              [&](cairo_t* cr) { chart.render(cr); });
  } catch (const afsd::plot::WriteError& e) {
    throw UsageError(std::string("--out: ") + e.what());
  }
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
