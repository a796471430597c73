// Cairo drawing helpers shared by afsd-plot and afsd-model's figures: colours, text, the plot area
// with its axes (value to pixel), grid and frame, a legend, and writing the picture as PNG, SVG or
// PDF so that a reader never sees half a file.
#pragma once

#include <cairo.h>

#include <array>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tools/plot/axis.hpp"

namespace afsd::plot {

struct Rgb {
  double r, g, b;
};

// 0xRRGGBB: each channel a multiple of 1/255, so a PNG holds it exactly and a test can read it back.
constexpr Rgb from_hex(unsigned rgb) {
  return {((rgb >> 16) & 0xffu) / 255.0, ((rgb >> 8) & 0xffu) / 255.0, (rgb & 0xffu) / 255.0};
}

// Tableau 10: distinct under common colour blindness; the tests read the first ones back.
inline constexpr std::array<Rgb, 10> kPalette{{{0x1f / 255.0, 0x77 / 255.0, 0xb4 / 255.0},
                                               {0xff / 255.0, 0x7f / 255.0, 0x0e / 255.0},
                                               {0x2c / 255.0, 0xa0 / 255.0, 0x2c / 255.0},
                                               {0xd6 / 255.0, 0x27 / 255.0, 0x28 / 255.0},
                                               {0x94 / 255.0, 0x67 / 255.0, 0xbd / 255.0},
                                               {0x8c / 255.0, 0x56 / 255.0, 0x4b / 255.0},
                                               {0xe3 / 255.0, 0x77 / 255.0, 0xc2 / 255.0},
                                               {0x7f / 255.0, 0x7f / 255.0, 0x7f / 255.0},
                                               {0xbc / 255.0, 0xbd / 255.0, 0x22 / 255.0},
                                               {0x17 / 255.0, 0xbe / 255.0, 0xcf / 255.0}}};
inline constexpr double kGridGrey = 0.88;
inline constexpr double kTickFontPx = 12.0;
inline constexpr double kLabelFontPx = 13.0;
inline constexpr double kTitleFontPx = 16.0;
inline constexpr double kMarkerRadiusPx = 3.5;
inline constexpr double kLineWidthPx = 1.5;
inline constexpr double kGapPx = 6.0;
inline constexpr double kSwatchPx = 24.0;  // width of a legend entry's sample

void set_colour(cairo_t* cr, const Rgb& c);

struct Rect {
  double x0, y0, x1, y1;
  bool contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

double text_width(cairo_t* cr, const std::string& s, double size_px);
// Text anchored by fractions of its box: (0, 0) top left, (0.5, 0.5) centre, (1, 1) bottom right.
void text(cairo_t* cr, const std::string& s, double x, double y, double size_px, double ax, double ay);
// A filled disc of kMarkerRadiusPx (or radius_px).
void marker(cairo_t* cr, double x, double y, double radius_px = kMarkerRadiusPx);

// White background and the sans-serif face every picture uses.
void begin_picture(cairo_t* cr);

// The plot area of a width x height picture: room on the left for the y ticks (and label), below
// for the x ticks and label, above for the title, and right_px on the right. Whole pixels.
Rect plot_area(cairo_t* cr, const Axis& y, double width_px, double height_px, bool with_title, bool with_ylabel,
               double right_px = 3 * kGapPx);

// A plot area and its two axes: values to pixels, grid, ticks and frame.
struct Frame {
  Rect area;
  Axis x;
  Axis y;

  double px_x(double v) const { return area.x0 + x.fraction(v) * (area.x1 - area.x0); }
  double px_y(double v) const { return area.y1 - y.fraction(v) * (area.y1 - area.y0); }

  void draw_grid_and_ticks(cairo_t* cr) const;
  // Restricts drawing to the plot area until the matching cairo_restore.
  void clip(cairo_t* cr) const;
  void draw_border(cairo_t* cr) const;
  // The bold title centred above the area, the x label at the bottom, the y label turned on the left.
  void draw_labels(cairo_t* cr, double height_px, const std::string& title, const std::string& xlabel,
                   const std::string& ylabel) const;
};

// One legend row: the label and what draws its sample in the kSwatchPx-wide box left of it,
// vertically centred on y.
struct LegendEntry {
  std::string label;
  std::function<void(cairo_t* cr, double x, double y)> swatch;
};

struct Size {
  double width, height;
};
Size legend_size(cairo_t* cr, const std::vector<LegendEntry>& entries);
// A white box with a grey border, top left at (x0, y0), one row per entry.
void draw_legend(cairo_t* cr, double x0, double y0, const std::vector<LegendEntry>& entries);

// A cairo context on a 1 x 1 image for measuring text before the picture exists, so the layout
// (and what --json reports of it) is the same whatever format is written.
class MeasuringContext {
 public:
  MeasuringContext();
  ~MeasuringContext();
  MeasuringContext(const MeasuringContext&) = delete;
  MeasuringContext& operator=(const MeasuringContext&) = delete;
  cairo_t* get() const { return cr_; }

 private:
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

enum class Format { kPng, kSvg, kPdf };

// From the file name's extension (.png, .svg, .pdf, any case); none for anything else.
std::optional<Format> format_of(const std::string& path);

// Writing failed; the message names the file and the reason ("cannot write FILE: ...").
struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Draws the picture (width x height pixels; points in SVG and PDF) into a temporary file beside
// out_path and renames it over out_path: a reader never sees half a file, and a failed run leaves
// whatever was there before.
void write_picture(const std::string& out_path, Format format, int width_px, int height_px,
                   const std::function<void(cairo_t*)>& draw);

// The same picture as an SVG document in memory (afsd-web serves the operating map so); throws
// WriteError when cairo fails.
std::string svg_text(int width_px, int height_px, const std::function<void(cairo_t*)>& draw);

}  // namespace afsd::plot
