// The reduced feeder DEM case every DEM test runs, so CI stays short: one blade turn, a 9 mm bed,
// 0.03 s per point, no plateau rule. The settled bed lives in one cache directory shared by all DEM tests (the CTest
// fixture dem_settled_bed settles it once, before them).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace afsd::test {

// The shared cache (build/test-dem-cache).
inline std::string dem_test_cache_dir() { return AFSD_DEM_TEST_CACHE_DIR; }

// A dem: section for the reduced case; `extra` lines (each "  key: value\n") go at its end.
inline std::string reduced_dem_section(const std::string& mode, const std::string& cache_dir,
                                       const std::string& extra = "") {
  return "dem:\n"
         "  mode: " +
         mode +
         "\n"
         "  blade_turns: 1\n"
         "  fill_height_mm: 9\n"
         "  duration_s: 0.03\n"
         "  transient_s: 0.01\n"
         "  until_steady: false\n"
         "  steady_window_s: 0.005\n"
         "  screw_bottom_above_outlet_mm: 4\n"
         "  threads: 1\n"
         "  cache_dir: " +
         cache_dir + "\n" + extra;
}

// The config text with its dem: section (the last section of the shipped file) replaced.
inline std::string with_dem_section(std::string config_text, const std::string& section) {
  const auto at = config_text.find("\ndem:\n");
  if (at == std::string::npos) return config_text + "\n" + section;
  return config_text.substr(0, at + 1) + section;
}

// A copy of the shipped config directory in `dir` whose afsd-feeder.yaml has the reduced dem:
// section; returns the config file.
inline std::filesystem::path write_reduced_config(const std::filesystem::path& dir, const std::string& mode) {
  std::filesystem::remove_all(dir);
  std::filesystem::copy(std::filesystem::path(AFSD_SOURCE_DIR) / "config", dir,
                        std::filesystem::copy_options::recursive);
  std::stringstream text;
  text << std::ifstream(dir / "afsd-feeder.yaml").rdbuf();
  std::ofstream(dir / "afsd-feeder.yaml")
      << with_dem_section(text.str(), reduced_dem_section(mode, dem_test_cache_dir()));
  return dir / "afsd-feeder.yaml";
}

}  // namespace afsd::test
