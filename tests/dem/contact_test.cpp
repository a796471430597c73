// Single-contact checks of the contact law against analytic results.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "models/dem/engine.hpp"
#include "models/dem/material.hpp"
#include "models/dem/size_distribution.hpp"
#include "tests/dem/dem_test_util.hpp"

namespace afsd::dem {
namespace {

constexpr double kRadius = 0.455e-3;

struct Impact {
  double restitution;
  double contact_time_s;
};

// A sphere hits the floor at impact_speed with no gravity; measures the rebound ratio and the time
// spent in contact.
Impact floor_impact(Material m, double impact_speed, double rayleigh_fraction) {
  EngineConfig cfg;
  cfg.materials = {m};
  cfg.gravity_m_s2 = {0, 0, 0};
  cfg.min_particle_radius_m = kRadius;
  cfg.rayleigh_fraction = rayleigh_fraction;
  Engine e(cfg);
  e.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  e.add_particle({{0, 0, kRadius + 1e-9}, {0, 0, -impact_speed}, {}, kRadius, 0});
  int contact_steps = 0;
  for (int s = 0; s < 1000000; ++s) {
    e.run(1);
    if (e.wall_contacts() > 0) {
      ++contact_steps;
    } else if (contact_steps > 0) {
      break;
    }
  }
  return {e.velocity_m_s(0).z / impact_speed, contact_steps * e.dt_s()};
}

TEST(DemContact, DampingCalibrationInvertsRestitution) {
  for (double e : {0.1, 0.25, 0.5, 0.9}) {
    EXPECT_NEAR(restitution_for_damping_ratio(damping_ratio_for_restitution(e)), e, 1e-6);
  }
  EXPECT_EQ(damping_ratio_for_restitution(1.0), 0.0);
  EXPECT_GT(damping_ratio_for_restitution(0.25), damping_ratio_for_restitution(0.5));
}

TEST(DemContact, PowderAClassesReproduceTable1) {
  const SizeDistribution a = SizeDistribution::powder_a();
  ASSERT_EQ(a.classes().size(), 10u);
  EXPECT_NEAR(a.mass_quantile_m(0.1), 0.82e-3, 0.01 * 0.82e-3);
  EXPECT_NEAR(a.mass_quantile_m(0.5), 0.91e-3, 0.01 * 0.91e-3);
  EXPECT_NEAR(a.mass_quantile_m(0.9), 1.02e-3, 0.01 * 1.02e-3);
  // Drawn by number so that the mass follows the classes: small spheres come more often.
  Rng rng(1);
  std::vector<double> mass(10, 0.0);
  double total = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double d = a.sample_diameter_m(rng);
    for (std::size_t c = 0; c < 10; ++c) {
      if (d == a.classes()[c].diameter_m) mass[c] += d * d * d;
    }
    total += d * d * d;
  }
  for (std::size_t c = 0; c < 10; ++c) EXPECT_NEAR(mass[c] / total, 0.1, 0.005) << "class " << c;
}

TEST(DemContact, RayleighTimeOfPowderA) {
  // pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)) = 261.5 MPa.
  const double g = 680e6 / 2.6;
  const double expected = kPi * kRadius * std::sqrt(2700.0 / g) / (0.1631 * 0.3 + 0.8766);
  EXPECT_NEAR(rayleigh_time_s(table2_material(), kRadius), expected, 1e-15);
  EXPECT_NEAR(expected, 4.96e-6, 0.01e-6);
}

TEST(DemContact, RestitutionOnThePlaneAtTheDefaultStep) {
  for (double v : {0.1, 0.5, 2.0}) {
    const Impact imp = floor_impact(table2_material(), v, 0.2);
    EXPECT_NEAR(imp.restitution, 0.25, 0.02 * 0.25) << "impact speed " << v;
  }
  Material bouncy = table2_material();
  bouncy.restitution = 0.8;
  EXPECT_NEAR(floor_impact(bouncy, 0.5, 0.2).restitution, 0.8, 0.02 * 0.8);
}

TEST(DemContact, ElasticHertzContactDuration) {
  Material elastic = table2_material();
  elastic.restitution = 1.0;
  const double v = 0.5;
  const Impact imp = floor_impact(elastic, v, 0.01);
  // Sphere on a rigid-equivalent wall of the same material: R* = R, m* = m, 1/E* = 2 (1 - nu^2) / E.
  const double m = test::sphere_mass_kg(2700.0, kRadius);
  const double e_star = 680e6 / (2.0 * (1.0 - 0.09));
  const double t_hertz = 2.868 * std::pow(m * m / (kRadius * e_star * e_star * v), 0.2);
  EXPECT_NEAR(imp.contact_time_s, t_hertz, 0.03 * t_hertz);
  EXPECT_NEAR(imp.restitution, 1.0, 0.01);
}

TEST(DemContact, HeadOnParticleRestitution) {
  EngineConfig cfg;
  cfg.gravity_m_s2 = {0, 0, 0};
  cfg.min_particle_radius_m = kRadius;
  Engine e(cfg);
  const double v = 0.4;
  e.add_particle({{-kRadius - 1e-9, 0, 0}, {v, 0, 0}, {}, kRadius, 0});
  e.add_particle({{kRadius + 1e-9, 0, 0}, {-v, 0, 0}, {}, kRadius, 0});
  bool touched = false;
  for (int s = 0; s < 100000; ++s) {
    e.run(1);
    if (e.particle_contacts() > 0) touched = true;
    if (touched && e.particle_contacts() == 0) break;
  }
  ASSERT_TRUE(touched);
  double v_after[2];
  for (std::size_t i = 0; i < 2; ++i) v_after[e.id(i)] = e.velocity_m_s(i).x;
  EXPECT_NEAR((v_after[1] - v_after[0]) / (2 * v), 0.25, 0.02 * 0.25);
}

}  // namespace
}  // namespace afsd::dem
