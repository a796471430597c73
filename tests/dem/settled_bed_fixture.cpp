// CTest fixture dem_settled_bed: settles the reduced feeder bed (tests/support/dem_config.hpp) into
// the shared test cache once, so every DEM test after it starts from the cached checkpoint.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/feeder_config.hpp"
#include "models/dem/io/feeder_cache.hpp"
#include "tests/support/dem_config.hpp"

namespace {

namespace fs = std::filesystem;

TEST(DemSettledBed, ReducedBedIsSettledIntoTheSharedCache) {
  const fs::path dir = fs::temp_directory_path() / ("afsd-dem-bed-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::copy(fs::path(AFSD_SOURCE_DIR) / "config", dir, fs::copy_options::recursive);
  std::ifstream in(dir / "afsd-feeder.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::ofstream(dir / "afsd-feeder.yaml")
      << afsd::test::with_dem_section(text.str(), afsd::test::reduced_dem_section("thread", afsd::test::dem_test_cache_dir()));
  const afsd::config::FeederConfig config = afsd::config::load_feeder_config(dir / "afsd-feeder.yaml");
  fs::remove_all(dir);

  const afsd::dem::FeederCase c = afsd::dem::io::feeder_case_from_config(config);
  const auto t0 = std::chrono::steady_clock::now();
  const auto settled = afsd::dem::io::settled_feeder_engine(c, config.gap_mm, config.dem.cache_dir);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(fs::exists(settled.file));
  EXPECT_GT(settled.engine->size(), 100u);
  std::cout << (settled.settled_now ? "settled now: " : "from the cache: ") << settled.file << ", "
            << settled.engine->size() << " particles, " << wall_s << " s\n";
}

}  // namespace
