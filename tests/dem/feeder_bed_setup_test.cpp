// CTest fixture dem_settled_bed: settles the reduced feeder case (tests/support/dem_config.hpp) once
// into the build's test cache, and checks the bed; every DEM test after it starts from it.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>

#include <filesystem>

#include "config/dem_case.hpp"
#include "config/feeder_config.hpp"
#include "models/dem/io/feeder_cache.hpp"
#include "tests/support/dem_config.hpp"

namespace {

using namespace afsd::dem;
namespace fs = std::filesystem;

TEST(FeederSettledBed, PouredBedRestsInTheFunnelAtTheFillLevel) {
  const fs::path dir = fs::temp_directory_path() / ("afsd-dem-bed-" + std::to_string(::getpid()));
  const auto config = afsd::config::load_feeder_config(afsd::test::write_reduced_config(dir, "off"));
  fs::remove_all(dir);
  const FeederCase c = afsd::config::feeder_case_from_config(config);
  fs::remove(io::settled_bed_path(c, AFSD_DEM_TEST_CACHE_DIR));  // settle now, as a first run would
  const io::SettledEngine s = io::settled_feeder_engine(c, 0.0, AFSD_DEM_TEST_CACHE_DIR);
  ASSERT_TRUE(s.settled_now);
  ASSERT_TRUE(fs::exists(s.file));
  const Engine& e = *s.engine;
  std::size_t n = 0;
  double z_max = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (e.removed(i)) continue;
    const Vec3 x = e.position_m(i);
    ++n;
    mass += e.mass_kg(i);
    z_max = std::max(z_max, x.z);
    EXPECT_LT(std::hypot(x.x, x.y), 10e-3) << "outside the funnel";
    EXPECT_GT(x.z, 0.0) << "below the closed outlet";
  }
  EXPECT_GT(n, 2000u);
  // The estimate that refuses too large a bed before pouring is an upper one, and not far off.
  EXPECT_LE(static_cast<double>(n), c.estimated_bed_particles());
  EXPECT_GE(static_cast<double>(n), 0.5 * c.estimated_bed_particles());
  EXPECT_LT(z_max, 9e-3 + 1e-12);  // trimmed to the fill level
  EXPECT_GT(z_max, 7e-3);          // and reaching close to it
  // At rest: kinetic energy well below that of the bed dropped by one particle diameter.
  EXPECT_LT(e.kinetic_energy_j(), 0.05 * mass * 9.81 * 0.91e-3);
  // A second call takes the cached bed.
  EXPECT_FALSE(io::settled_feeder_engine(c, 3.0, AFSD_DEM_TEST_CACHE_DIR).settled_now);
}

}  // namespace
