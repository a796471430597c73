#include "tools/plot/canvas.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

namespace afsd::plot {

void set_colour(cairo_t* cr, const Rgb& c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

double text_width(cairo_t* cr, const std::string& s, double size_px) {
  cairo_set_font_size(cr, size_px);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

void text(cairo_t* cr, const std::string& s, double x, double y, double size_px, double ax, double ay) {
  cairo_set_font_size(cr, size_px);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double height = fe.ascent + fe.descent;
  cairo_move_to(cr, x - ax * text_width(cr, s, size_px), y - ay * height + fe.ascent);
  cairo_show_text(cr, s.c_str());
}

void marker(cairo_t* cr, double x, double y, double radius_px) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, x, y, radius_px, 0.0, 2.0 * std::numbers::pi);
  cairo_fill(cr);
}

void begin_picture(cairo_t* cr) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
}

Rect plot_area(cairo_t* cr, const Axis& y, double width_px, double height_px, bool with_title, bool with_ylabel,
               double right_px) {
  double widest_tick_px = 0.0;
  for (const double t : y.ticks)
    widest_tick_px = std::max(widest_tick_px, text_width(cr, tick_label(y, t), kTickFontPx));
  const double left = kGapPx + (with_ylabel ? kLabelFontPx + 2 * kGapPx : 0.0) + widest_tick_px + kGapPx;
  const double top = with_title ? kTitleFontPx + 3 * kGapPx : 2 * kGapPx;
  const double bottom = kTickFontPx + 2 * kGapPx + kLabelFontPx + 2 * kGapPx;
  return {std::round(left), std::round(top), std::round(width_px - right_px), std::round(height_px - bottom)};
}

void Frame::draw_grid_and_ticks(cairo_t* cr) const {
  cairo_set_line_width(cr, 1.0);
  for (const double t : x.ticks) {
    const double px = std::round(px_x(t)) + 0.5;  // pixel centre: crisp one-pixel lines
    cairo_set_source_rgb(cr, kGridGrey, kGridGrey, kGridGrey);
    cairo_move_to(cr, px, area.y0);
    cairo_line_to(cr, px, area.y1);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, tick_label(x, t), px, area.y1 + kGapPx, kTickFontPx, 0.5, 0.0);
  }
  for (const double t : y.ticks) {
    const double py = std::round(px_y(t)) + 0.5;
    cairo_set_source_rgb(cr, kGridGrey, kGridGrey, kGridGrey);
    cairo_move_to(cr, area.x0, py);
    cairo_line_to(cr, area.x1, py);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, tick_label(y, t), area.x0 - kGapPx, py, kTickFontPx, 1.0, 0.5);
  }
}

void Frame::clip(cairo_t* cr) const {
  cairo_save(cr);
  cairo_rectangle(cr, area.x0, area.y0, area.x1 - area.x0, area.y1 - area.y0);
  cairo_clip(cr);
}

void Frame::draw_border(cairo_t* cr) const {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, area.x0 + 0.5, area.y0 + 0.5, area.x1 - area.x0 - 1.0, area.y1 - area.y0 - 1.0);
  cairo_stroke(cr);
}

void Frame::draw_labels(cairo_t* cr, double height_px, const std::string& title, const std::string& xlabel,
                        const std::string& ylabel) const {
  cairo_set_source_rgb(cr, 0, 0, 0);
  if (!title.empty()) {
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    text(cr, title, 0.5 * (area.x0 + area.x1), kGapPx, kTitleFontPx, 0.5, 0.0);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  text(cr, xlabel, 0.5 * (area.x0 + area.x1), height_px - kGapPx, kLabelFontPx, 0.5, 1.0);
  if (!ylabel.empty()) {
    cairo_save(cr);
    cairo_translate(cr, kGapPx, 0.5 * (area.y0 + area.y1));
    cairo_rotate(cr, -std::numbers::pi / 2.0);
    text(cr, ylabel, 0.0, 0.0, kLabelFontPx, 0.5, 0.0);
    cairo_restore(cr);
  }
}

namespace {
constexpr double kLegendRowPx = kTickFontPx + kGapPx;
}  // namespace

Size legend_size(cairo_t* cr, const std::vector<LegendEntry>& entries) {
  double widest_px = 0.0;
  for (const auto& e : entries) widest_px = std::max(widest_px, text_width(cr, e.label, kTickFontPx));
  return {std::round(3 * kGapPx + kSwatchPx + widest_px),
          std::round(kGapPx + kLegendRowPx * static_cast<double>(entries.size()))};
}

void draw_legend(cairo_t* cr, double x0, double y0, const std::vector<LegendEntry>& entries) {
  const Size size = legend_size(cr, entries);
  cairo_rectangle(cr, std::round(x0) + 0.5, std::round(y0) + 0.5, size.width, size.height);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double y = y0 + kGapPx + kLegendRowPx * (static_cast<double>(i) + 0.5);
    const double x = x0 + kGapPx;
    cairo_save(cr);
    entries[i].swatch(cr, x, y);
    cairo_restore(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, entries[i].label, x + kSwatchPx + kGapPx, y, kTickFontPx, 0.0, 0.5);
  }
}

MeasuringContext::MeasuringContext()
    : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1)), cr_(cairo_create(surface_)) {
  begin_picture(cr_);
}

MeasuringContext::~MeasuringContext() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

std::optional<Format> format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return Format::kPng;
  if (ext == ".svg") return Format::kSvg;
  if (ext == ".pdf") return Format::kPdf;
  return std::nullopt;
}

namespace {

// Draws the picture on `surface`; the status of the drawing.
cairo_status_t draw_on(cairo_surface_t* surface, const std::function<void(cairo_t*)>& draw) {
  cairo_status_t status = cairo_surface_status(surface);
  if (status == CAIRO_STATUS_SUCCESS) {
    cairo_t* cr = cairo_create(surface);
    begin_picture(cr);
    draw(cr);
    status = cairo_status(cr);
    cairo_destroy(cr);
  }
  return status;
}

// Finishes and frees `surface`; `status`, or the surface's own if the drawing went well.
cairo_status_t finish(cairo_surface_t* surface, cairo_status_t status) {
  cairo_surface_finish(surface);  // a vector surface writes its last bytes here
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  return status;
}

// Draws on a fresh surface of the format writing to tmp_path; the status of the finished surface.
cairo_status_t draw_to(const std::string& tmp_path, Format format, int width_px, int height_px,
                       const std::function<void(cairo_t*)>& draw) {
  cairo_surface_t* surface = nullptr;
  switch (format) {
    case Format::kPng: surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_px, height_px); break;
    case Format::kSvg: surface = cairo_svg_surface_create(tmp_path.c_str(), width_px, height_px); break;
    case Format::kPdf: surface = cairo_pdf_surface_create(tmp_path.c_str(), width_px, height_px); break;
  }
  cairo_status_t status = draw_on(surface, draw);
  if (status == CAIRO_STATUS_SUCCESS && format == Format::kPng) {
    status = cairo_surface_write_to_png(surface, tmp_path.c_str());
  }
  return finish(surface, status);
}

// cairo_svg_surface_create_for_stream's writer: the document grows in the std::string `closure`.
cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

std::string svg_text(int width_px, int height_px, const std::function<void(cairo_t*)>& draw) {
  std::string svg;
  cairo_surface_t* surface = cairo_svg_surface_create_for_stream(append_to_string, &svg, width_px, height_px);
  const cairo_status_t status = finish(surface, draw_on(surface, draw));
  if (status != CAIRO_STATUS_SUCCESS)
    throw WriteError(std::string("cannot draw SVG: ") + cairo_status_to_string(status));
  return svg;
}

void write_picture(const std::string& out_path, Format format, int width_px, int height_px,
                   const std::function<void(cairo_t*)>& draw) {
  const std::string tmp_path = out_path + "." + std::to_string(::getpid()) + ".tmp";
  const cairo_status_t status = draw_to(tmp_path, format, width_px, height_px, draw);
  if (status != CAIRO_STATUS_SUCCESS) {
    std::remove(tmp_path.c_str());
    throw WriteError("cannot write " + out_path + ": " + cairo_status_to_string(status));
  }
  std::error_code ec;
  std::filesystem::rename(tmp_path, out_path, ec);
  if (ec) {
    std::remove(tmp_path.c_str());
    throw WriteError("cannot write " + out_path + ": " + ec.message());
  }
}

}  // namespace afsd::plot
