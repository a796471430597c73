// Engine-level checks: conservation, a poured bed, reproducibility with threads, checkpoint/restart.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <vector>

#include "models/dem/engine.hpp"
#include "models/dem/insertion.hpp"
#include "models/dem/io/checkpoint.hpp"
#include "models/dem/scenarios.hpp"
#include "tests/dem/dem_test_util.hpp"

namespace afsd::dem {
namespace {

Vec3 linear_momentum(const Engine& e) {
  Vec3 p;
  for (std::size_t i = 0; i < e.size(); ++i) p += e.velocity_m_s(i) * e.mass_kg(i);
  return p;
}

Vec3 angular_momentum(const Engine& e) {
  Vec3 l;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double inertia = 0.4 * e.mass_kg(i) * e.radius_m(i) * e.radius_m(i);
    l += cross(e.position_m(i), e.velocity_m_s(i) * e.mass_kg(i)) + e.angular_velocity_rad_s(i) * inertia;
  }
  return l;
}

// No gravity, the Rayleigh step of a 0.4 mm sphere.
EngineConfig quiet_config() {
  EngineConfig cfg;
  cfg.gravity_m_s2 = {0, 0, 0};
  cfg.min_particle_radius_m = 0.4e-3;
  return cfg;
}

TEST(DemEngine, ObliqueCollisionWithSpinConservesMomentum) {
  Engine e(quiet_config());
  e.add_particle({{0, 0, 0}, {0.3, 0.05, 0}, {0, 200, 500}, 0.5e-3, 0});
  e.add_particle({{1.2e-3, 0.4e-3, 0.1e-3}, {-0.2, 0, 0.02}, {-300, 0, 100}, 0.4e-3, 0});
  const Vec3 p0 = linear_momentum(e), l0 = angular_momentum(e);
  bool touched = false;
  for (int s = 0; s < 20000; ++s) {
    e.run(1);
    touched = touched || e.particle_contacts() > 0;
  }
  ASSERT_TRUE(touched);
  const Vec3 dp = linear_momentum(e) - p0, dl = angular_momentum(e) - l0;
  EXPECT_LT(norm(dp), 1e-12 * norm(p0));
  EXPECT_LT(norm(dl), 1e-9 * norm(l0));
  // The collision did something: both spins changed.
  EXPECT_GT(norm(e.angular_velocity_rad_s(0) - e.angular_velocity_rad_s(1)), 0.0);
}

// A small bed of powder A poured into a tube on a floor, from a region of the given height. Young's
// modulus is a further 1/1000 down so the tests run in seconds also under sanitizers (the time step
// grows about 30-fold); overlaps stay below 1 % of a radius, and the packing of a bed at rest hardly
// depends on stiffness.
std::unique_ptr<Engine> small_bed(int threads, std::size_t particles, std::uint64_t seed, double tube_radius_m = 5e-3,
                                  double pour_height_m = 14e-3) {
  const SizeDistribution sizes = SizeDistribution::powder_a();
  EngineConfig cfg;
  cfg.materials[0].youngs_modulus_pa = 6.8e5;
  cfg.min_particle_radius_m = 0.5 * sizes.min_diameter_m();
  cfg.threads = threads;
  auto e = std::make_unique<Engine>(cfg);
  e->add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  e->add_wall(Wall("tube", CylinderGeometry{{0, 0, 0}, {0, 0, 1}, tube_radius_m}));
  Rng rng(seed);
  InsertRequest req;
  req.count = particles;
  const InsertResult got = insert_random(
      *e, CylinderRegion{{0, 0, 0.2e-3}, {0, 0, 1}, tube_radius_m - 0.1e-3, pour_height_m}, sizes, req, rng);
  EXPECT_EQ(got.count, particles);
  return e;
}

TEST(DemEngine, PouredBedComesToRestAtAPhysicalPackingFraction) {
  auto e = small_bed(1, 400, 7, 4e-3, 14e-3);
  const auto steps = static_cast<std::uint64_t>(0.2 / e->dt_s());
  double ke_peak = 0.0;
  for (std::uint64_t done = 0; done < steps; done += 100) {
    e->run(100);
    ke_peak = std::max(ke_peak, e->kinetic_energy_j());
  }
  const double ke_end = e->kinetic_energy_j();
  double z_top = 0.0, weight = 0.0;
  for (std::size_t i = 0; i < e->size(); ++i) {
    z_top = std::max(z_top, e->position_m(i).z);
    weight += e->mass_kg(i) * 9.81;
  }
  // At rest: the kinetic energy has decayed by five orders of magnitude from the pour, and the
  // particles' rms speed is below 1 mm/s (they hit the bed at about 0.4 m/s).
  EXPECT_LT(ke_end, 1e-5 * ke_peak);
  EXPECT_LT(std::sqrt(2.0 * ke_end / (weight / 9.81)), 1e-3);
  // Floor and tube carry the weight.
  EXPECT_NEAR(-(e->wall(0).step_force_n().z + e->wall(1).step_force_n().z), weight, 0.02 * weight);
  // Core of the bed, a particle diameter away from the tube and the floor, below the surface layer.
  const double z_lo = 1e-3, z_hi = z_top - 1.5e-3;
  ASSERT_GT(z_hi - z_lo, 1.5e-3);
  const RegionProbe core = probe(*e, CylinderRegion{{0, 0, z_lo}, {0, 0, 1}, 3.0e-3, z_hi - z_lo});
  EXPECT_GT(core.packing_fraction, 0.50);
  EXPECT_LT(core.packing_fraction, 0.66);
  EXPECT_GT(e->mean_coordination(), 3.0);
}

// Bit for bit, component by component (bit_cast: -0.0 differs from 0.0 and NaN equals itself).
bool bitwise_equal(const Vec3& a, const Vec3& b) {
  using Bits = std::uint64_t;
  return std::bit_cast<Bits>(a.x) == std::bit_cast<Bits>(b.x) && std::bit_cast<Bits>(a.y) == std::bit_cast<Bits>(b.y) &&
         std::bit_cast<Bits>(a.z) == std::bit_cast<Bits>(b.z);
}

void expect_bitwise_equal(const Engine& a, const Engine& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.step_count(), b.step_count());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id(i), b.id(i));
    const Vec3 va[4] = {a.position_m(i), a.velocity_m_s(i), a.angular_velocity_rad_s(i), a.force_n(i)};
    const Vec3 vb[4] = {b.position_m(i), b.velocity_m_s(i), b.angular_velocity_rad_s(i), b.force_n(i)};
    for (int k = 0; k < 4; ++k) ASSERT_TRUE(bitwise_equal(va[k], vb[k])) << "particle " << i << ", vector " << k;
  }
  for (std::size_t w = 0; w < a.wall_count(); ++w) {
    ASSERT_TRUE(bitwise_equal(a.wall(w).force_n(), b.wall(w).force_n())) << "wall " << w;
  }
}

TEST(DemEngine, SameSeedAndThreadCountGiveBitwiseIdenticalRuns) {
  // One thread is trivially repeatable; two and three share rows and force buffers.
  for (int threads : {2, 3}) {
    auto a = small_bed(threads, 200, 11, 5e-3, 5e-3);
    auto b = small_bed(threads, 200, 11, 5e-3, 5e-3);
    a->run(600);
    b->run(600);
    ASSERT_GT(a->particle_contacts(), 20u) << "too few contacts to test the reduction";
    expect_bitwise_equal(*a, *b);
  }
}

TEST(DemEngine, ThreadsChangeRoundingOnlyNotPhysics) {
  auto one = small_bed(1, 200, 11, 5e-3, 5e-3);
  auto two = small_bed(2, 200, 11, 5e-3, 5e-3);
  one->run(100);
  two->run(100);
  // Summation order differs, so bits may differ, but only at rounding level this early.
  double max_dx = 0.0;
  for (std::size_t i = 0; i < one->size(); ++i)
    max_dx = std::max(max_dx, norm(one->position_m(i) - two->position_m(i)));
  EXPECT_LT(max_dx, 1e-9);
}

TEST(DemEngine, MixedMaterialsTakeTheirCoefficientsPerPair) {
  // The same bed once with one material and once with two identical ones, alternating: the second
  // looks the coefficients up per pair instead of once, which may round differently, nothing more.
  auto one = small_bed(1, 200, 11, 5e-3, 5e-3);
  EngineConfig cfg = one->config();
  cfg.materials.push_back(cfg.materials[0]);
  Engine two(cfg);
  for (std::size_t w = 0; w < one->wall_count(); ++w) two.add_wall(one->wall(w));
  for (std::size_t i = 0; i < one->size(); ++i) {
    two.add_particle({one->position_m(i), one->velocity_m_s(i), one->angular_velocity_rad_s(i), one->radius_m(i),
                      static_cast<int>(i % 2)});
  }
  one->run(600);
  two.run(600);
  ASSERT_GT(two.particle_contacts(), 20u);
  double max_dx = 0.0;
  for (std::size_t i = 0; i < one->size(); ++i) max_dx = std::max(max_dx, norm(one->position_m(i) - two.position_m(i)));
  EXPECT_LT(max_dx, 1e-9) << max_dx;
}

TEST(DemEngine, CheckpointRestartContinuesBitwiseIdentically) {
  for (int threads : {1, 2}) {
    auto a = small_bed(threads, 200, 5, 5e-3, 5e-3);
    a->run(400);
    std::stringstream saved;
    io::save_checkpoint(*a, saved);
    a->run(600);

    auto b = small_bed(threads, 200, 99, 5e-3, 5e-3);  // other particles: the checkpoint replaces them
    io::load_checkpoint(*b, saved, "memory");
    b->run(600);
    ASSERT_GT(a->rebuilds(), 2u);
    expect_bitwise_equal(*a, *b);
  }
}

TEST(DemEngine, RemovedParticlesLeaveAndInsertedOnesJoin) {
  auto e = small_bed(2, 200, 3);
  e->run(300);
  const auto removed = e->remove_particles_if([&](std::size_t i) { return e->position_m(i).x > 0.0; });
  EXPECT_GT(removed.count, 50u);
  EXPECT_GT(removed.mass_kg, 0.0);
  e->run(1);
  EXPECT_EQ(e->size(), 200u - removed.count);
  for (std::size_t i = 0; i < e->size(); ++i) EXPECT_FALSE(e->removed(i));
  Rng rng(4);
  InsertRequest req;
  req.count = 20;
  const auto added =
      insert_random(*e, CylinderRegion{{0, 0, 16e-3}, {0, 0, 1}, 4e-3, 4e-3}, SizeDistribution::powder_a(), req, rng);
  EXPECT_EQ(added.count, 20u);
  e->run(20);
  EXPECT_EQ(e->size(), 220u - removed.count);
}

// A column of two spheres at rest on a floor: the lower one is pressed by the floor with the weight
// of both and by the upper one with the upper one's weight; the largest force on each is what the
// feeder counts particles "carrying more than 2 N" by.
TEST(DemEngine, MaxContactNormalForceIsTheLargestContactLoadAtRest) {
  EngineConfig cfg;
  cfg.min_particle_radius_m = 0.5e-3;
  Engine e(cfg);
  e.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  ParticleState p;
  p.radius_m = 0.5e-3;
  p.position_m = {0, 0, 0.5e-3};
  e.add_particle(p);
  p.position_m = {0, 0, 1.5e-3};
  e.add_particle(p);
  EXPECT_THROW(e.max_contact_normal_force_n(), std::logic_error);  // no step yet: no lists
  e.run(static_cast<std::uint64_t>(0.05 / e.dt_s()));              // damped to rest
  const double weight_n = e.mass_kg(0) * 9.81;
  const std::vector<double> f = e.max_contact_normal_force_n();
  ASSERT_EQ(f.size(), 2u);
  const std::size_t lower = e.position_m(0).z < e.position_m(1).z ? 0 : 1;
  EXPECT_NEAR(f[lower], 2.0 * weight_n, 0.02 * weight_n);
  EXPECT_NEAR(f[1 - lower], weight_n, 0.02 * weight_n);
}

TEST(DemEngine, TimeStepIsTheRayleighFraction) {
  EngineConfig cfg;
  cfg.min_particle_radius_m = 0.41e-3;
  Engine e(cfg);
  EXPECT_DOUBLE_EQ(e.dt_s(), 0.2 * rayleigh_time_s(table2_material(), 0.41e-3));
  EXPECT_DOUBLE_EQ(e.rayleigh_time_s(), rayleigh_time_s(table2_material(), 0.41e-3));
}

TEST(DemEngine, AddParticleRefusesAStateThatIsNotFinite) {
  Engine e(quiet_config());
  const double nan = std::nan("");
  EXPECT_THROW(e.add_particle({{nan, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0.5e-3, 0}), std::invalid_argument);
  EXPECT_THROW(e.add_particle({{0, 0, 0}, {0, HUGE_VAL, 0}, {0, 0, 0}, 0.5e-3, 0}), std::invalid_argument);
  EXPECT_THROW(e.add_particle({{0, 0, 0}, {0, 0, 0}, {0, 0, nan}, 0.5e-3, 0}), std::invalid_argument);
  EXPECT_THROW(e.add_particle({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, HUGE_VAL, 0}), std::invalid_argument);
  EXPECT_EQ(e.size(), 0u);
}

TEST(DemEngine, AddWallRefusesAZeroAreaTriangleByNumber) {
  Engine e(quiet_config());
  TriangleMesh mesh;
  mesh.vertices_m = {{0, 0, 0}, {1e-3, 0, 0}, {0, 1e-3, 0}, {2e-3, 0, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 1, 3}};  // the second has its corners on the x axis
  try {
    e.add_wall(Wall("plate", mesh));
    FAIL() << "a zero-area triangle was taken";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("wall 'plate': triangle 2 of 2 has zero area"), std::string::npos)
        << error.what();
  }
  mesh.triangles = {{0, 1, 2}, {2, 2, 1}};  // a repeated corner
  EXPECT_THROW(e.add_wall(Wall("plate", mesh)), std::invalid_argument);
  EXPECT_EQ(e.wall_count(), 0u);
  mesh.triangles = {{0, 1, 2}};
  EXPECT_EQ(e.add_wall(Wall("plate", mesh)), 0u);
}

TEST(DemEngine, AParticleTurningNaNStopsTheRunWithItsIdNamed) {
  // Two particles with one centre: the contact normal is 0/0 and both states turn NaN at once.
  Engine e(quiet_config());
  e.add_particle({{1e-3, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0.5e-3, 0});
  e.add_particle({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0.5e-3, 0});
  e.add_particle({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, 0.5e-3, 0});
  try {
    e.run(10);
    FAIL() << "the run went on with NaN particles";
  } catch (const NonFiniteStateError& error) {  // the documented error, by type (docs/fuzzing.md)
    const std::string what = error.what();
    EXPECT_NE(what.find("has a non-finite state"), std::string::npos) << what;
    EXPECT_TRUE(what.find("particle id 1 ") != std::string::npos || what.find("particle id 2 ") != std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace afsd::dem
