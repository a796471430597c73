// The reduced feeder DEM case every DEM test runs, so CI stays short: one blade turn, a 9 mm bed,
// 0.03 s per point, no plateau rule. The settled bed lives in one cache directory shared by all DEM tests (the CTest
// fixture dem_settled_bed settles it once, before them).
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "tests/support/yaml_edit.hpp"

namespace afsd::test {

// The shared cache (build/test-dem-cache).
inline std::string dem_test_cache_dir() { return AFSD_DEM_TEST_CACHE_DIR; }

// A dem: section for the reduced case, the whole section (the shipped one's other keys take their
// defaults); a test sets further keys of it with set_key(root, "dem.KEY", value).
inline YAML::Node reduced_dem_section(const std::string& mode, const std::string& cache_dir) {
  YAML::Node dem;
  dem["mode"] = mode;
  dem["blade_turns"] = "1";
  dem["fill_height_mm"] = "9";
  dem["duration_s"] = "0.03";
  dem["transient_s"] = "0.01";
  dem["until_steady"] = "false";
  dem["steady_window_s"] = "0.005";
  dem["screw_bottom_above_outlet_mm"] = "4";
  dem["threads"] = "1";
  dem["cache_dir"] = cache_dir;
  return dem;
}

// A copy of the shipped config directory in `dir` whose afsd-feeder.yaml has the reduced dem:
// section; returns the config file.
inline std::filesystem::path write_reduced_config(const std::filesystem::path& dir, const std::string& mode) {
  std::filesystem::remove_all(dir);
  std::filesystem::copy(std::filesystem::path(AFSD_SOURCE_DIR) / "config", dir,
                        std::filesystem::copy_options::recursive);
  YAML::Node config = YAML::LoadFile((dir / "afsd-feeder.yaml").string());
  set_key(config, "dem", reduced_dem_section(mode, dem_test_cache_dir()));
  write_yaml(dir / "afsd-feeder.yaml", config);
  return dir / "afsd-feeder.yaml";
}

}  // namespace afsd::test
