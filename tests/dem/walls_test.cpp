// Walls: rolling resistance on a slope, the Coulomb limit in sliding, meshes against planes, loads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "models/dem/engine.hpp"
#include "tests/dem/dem_test_util.hpp"

namespace afsd::dem {
namespace {

constexpr double kRadius = 0.455e-3;
constexpr double kG = 9.81;

EngineConfig config_with(Material m, Vec3 gravity) {
  EngineConfig cfg;
  cfg.materials = {m};
  cfg.gravity_m_s2 = gravity;
  cfg.min_particle_radius_m = kRadius;
  return cfg;
}

// A sphere put down at rest on the floor z = 0 with gravity tilted by slope_deg about y (the same as
// a plane tilted the other way); returns the engine after `seconds`.
struct SlopeResult {
  double speed_m_s, displacement_m, slip_m_s;
};
SlopeResult on_slope(double slope_deg, double seconds) {
  const double a = slope_deg * kPi / 180.0;
  Engine e(config_with(table2_material(), {kG * std::sin(a), 0, -kG * std::cos(a)}));
  e.add_wall(Wall("slope", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  const double m = test::sphere_mass_kg(2700.0, kRadius);
  const double z0 = kRadius - test::resting_overlap_m(e, kRadius, m, kG * std::cos(a));
  e.add_particle({{0, 0, z0}, {}, {}, kRadius, 0});
  e.run(static_cast<std::uint64_t>(seconds / e.dt_s()));
  const Vec3 v = e.velocity_m_s(0), w = e.angular_velocity_rad_s(0);
  // Rolling without slip in +x needs omega_y r = v_x.
  return {norm(v), norm(e.position_m(0) - Vec3{0, 0, z0}), std::abs(w.y * kRadius - v.x)};
}

TEST(DemWalls, SphereRestsOnASlopeBelowTheRollingResistanceAngle) {
  // mu_r = 0.4 holds the sphere up to atan(0.4) = 21.8 deg (gravity torque m g r sin <= mu_r r m g cos).
  const SlopeResult r = on_slope(15.0, 0.1);
  EXPECT_LT(r.speed_m_s, 1e-4);
  EXPECT_LT(r.displacement_m, 0.05 * kRadius);
}

TEST(DemWalls, SphereRollsDownASlopeAboveIt) {
  // Fully mobilised rolling torque: a = g (sin - mu_r cos) / (1 + 2/5); friction needed stays below mu.
  const double slope_deg = 25.0, t = 0.1;
  const double a = slope_deg * kPi / 180.0;
  const double expected = kG * (std::sin(a) - 0.4 * std::cos(a)) / 1.4 * t;
  const SlopeResult r = on_slope(slope_deg, t);
  EXPECT_NEAR(r.speed_m_s, expected, 0.05 * expected);
  EXPECT_LT(r.slip_m_s, 0.02 * r.speed_m_s);
}

TEST(DemWalls, SlidingSphereObeysCoulombAndEndsRollingAtFiveSevenths) {
  Material m = table2_material();
  m.rolling_friction = 0.0;  // the classic result is for rolling without resistance
  Engine e(config_with(m, {0, 0, -kG}));
  const std::size_t floor = e.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  const double mass = test::sphere_mass_kg(2700.0, kRadius);
  const double v0 = 0.2;
  e.add_particle({{0, 0, kRadius - test::resting_overlap_m(e, kRadius, mass, kG)}, {v0, 0, 0}, {}, kRadius, 0});
  const double slip_time_s = 2.0 / 7.0 * v0 / (0.5 * kG);
  double max_ratio = 0.0, min_sliding_ratio = 1e9;
  const auto steps = static_cast<std::uint64_t>(2.0 * slip_time_s / e.dt_s());
  for (std::uint64_t s = 0; s < steps; ++s) {
    e.run(1);
    const Vec3 f = e.wall(floor).step_force_n();
    const double ratio = std::hypot(f.x, f.y) / std::abs(f.z);
    max_ratio = std::max(max_ratio, ratio);
    const double t = e.time_s();
    if (t > 0.1 * slip_time_s && t < 0.9 * slip_time_s) min_sliding_ratio = std::min(min_sliding_ratio, ratio);
  }
  EXPECT_LE(max_ratio, 0.5 * (1.0 + 1e-9));
  EXPECT_GE(min_sliding_ratio, 0.5 * (1.0 - 1e-6));
  EXPECT_NEAR(e.velocity_m_s(0).x, 5.0 / 7.0 * v0, 0.01 * 5.0 / 7.0 * v0);
  EXPECT_NEAR(e.angular_velocity_rad_s(0).y * kRadius, e.velocity_m_s(0).x, 1e-3 * v0);
}

// A tessellated square floor (4 x 4 cells, 32 triangles) in place of the plane.
TriangleMesh tessellated_floor(double half_width_m) {
  TriangleMesh mesh;
  const int n = 4;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      mesh.vertices_m.push_back(
          {-half_width_m + 2 * half_width_m * i / n, -half_width_m + 2 * half_width_m * j / n, 0});
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      mesh.triangles.push_back({a, b, d});
      mesh.triangles.push_back({a, d, c});
    }
  }
  return mesh;
}

TEST(DemWalls, MeshFloorActsLikeThePlaneAlsoOnEdgesAndVertices) {
  // Centres over a face, over an interior edge and over a vertex shared by six triangles: the rebound
  // must be the plane's each time (edge and vertex duplicates of the face contact must not count).
  const double half = 2e-3;
  for (const Vec3 xy : {Vec3{0.3e-3, 0.2e-3, 0}, Vec3{0.25e-3, 0.0, 0}, Vec3{0.0, 0.0, 0}}) {
    double restitution[2];
    for (int use_mesh = 0; use_mesh < 2; ++use_mesh) {
      Engine e(config_with(table2_material(), {0, 0, 0}));
      if (use_mesh) {
        e.add_wall(Wall("floor", tessellated_floor(half)));
      } else {
        e.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
      }
      e.add_particle({xy + Vec3{0, 0, kRadius + 1e-9}, {0, 0, -0.5}, {}, kRadius, 0});
      for (int s = 0; s < 200 && e.velocity_m_s(0).z <= 0.0; ++s) e.run(1);
      e.run(200);
      restitution[use_mesh] = e.velocity_m_s(0).z / 0.5;
    }
    EXPECT_NEAR(restitution[1], restitution[0], 1e-9) << "at x=" << xy.x << " y=" << xy.y;
  }
}

TEST(DemWalls, RestingSphereLoadsTheFloorWithItsWeight) {
  Engine e(config_with(table2_material(), {0, 0, -kG}));
  const std::size_t floor = e.add_wall(Wall("floor", tessellated_floor(2e-3)));
  const double mass = test::sphere_mass_kg(2700.0, kRadius);
  e.add_particle({{0.1e-3, 0.1e-3, kRadius - test::resting_overlap_m(e, kRadius, mass, kG)}, {}, {}, kRadius, 0});
  e.run(20000);
  EXPECT_NEAR(e.wall(floor).step_force_n().z, -mass * kG, 1e-3 * mass * kG);
  EXPECT_EQ(e.wall(floor).load_steps(), 20000u);
}

TEST(DemWalls, SphereInsideATubeBouncesOffItsInnerSurface) {
  Engine e(config_with(table2_material(), {0, 0, 0}));
  e.add_wall(Wall("tube", CylinderGeometry{{0, 0, 0}, {0, 0, 1}, 5e-3}));
  e.add_particle({{5e-3 - kRadius - 1e-9, 0, 0}, {0.5, 0, 0}, {}, kRadius, 0});
  e.run(400);
  EXPECT_NEAR(e.velocity_m_s(0).x, -0.25 * 0.5, 0.02 * 0.25 * 0.5);
}

TEST(DemWalls, TurningDrumDragsARestingSphereAndFeelsTheTorque) {
  // A sphere at the bottom of a tube turning about its axis (y) is carried along by friction; the
  // tube feels the opposite tangential force, i.e. a torque about its axis of sign opposite to omega.
  Engine e(config_with(table2_material(), {0, 0, -kG}));
  WallMotion motion;
  motion.rotation_axis = {0, 1, 0};
  motion.omega_rad_s = 1.0;
  const std::size_t shell = e.add_wall(Wall("shell", CylinderGeometry{{0, 0, 0}, {0, 1, 0}, 5e-3}, motion));
  const double mass = test::sphere_mass_kg(2700.0, kRadius);
  e.add_particle({{0, 0, -5e-3 + kRadius - test::resting_overlap_m(e, kRadius, mass, kG)}, {}, {}, kRadius, 0});
  e.run(5000);
  EXPECT_LT(e.wall(shell).step_torque_nm().y, 0.0);
  // Rotation +omega about y moves the bottom point (z < 0) towards -x.
  EXPECT_LT(e.velocity_m_s(0).x, 0.0);
}

}  // namespace
}  // namespace afsd::dem
