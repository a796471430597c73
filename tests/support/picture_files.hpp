// For tests of the tools that draw pictures: a PNG read back with cairo as 0xRRGGBB pixels, and the
// names of the files in a folder (a failed run writes nothing, not even a temporary file).
#pragma once

#include <cairo.h>

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace afsd::test {

struct Image {
  int width = 0;  // 0 when the file is no PNG cairo can read
  int height = 0;
  std::vector<std::uint32_t> rgb;  // row-major 0xRRGGBB
  std::uint32_t at(int x, int y) const { return rgb[static_cast<std::size_t>(y * width + x)]; }
};

inline Image load_png(const std::filesystem::path& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  Image img;
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    cairo_surface_flush(s);
    img.width = cairo_image_surface_get_width(s);
    img.height = cairo_image_surface_get_height(s);
    const int stride = cairo_image_surface_get_stride(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    for (int y = 0; y < img.height; ++y) {
      const auto* row = reinterpret_cast<const std::uint32_t*>(data + y * stride);
      for (int x = 0; x < img.width; ++x) img.rgb.push_back(row[x] & 0xffffffu);
    }
  }
  cairo_surface_destroy(s);
  return img;
}

inline std::set<std::string> file_names(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

}  // namespace afsd::test
