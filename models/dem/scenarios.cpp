#include "models/dem/scenarios.hpp"

#include <cmath>

namespace afsd::dem {

std::unique_ptr<Engine> make_settled_bed(const SettledBedCase& c) {
  EngineConfig cfg;
  cfg.dt_s = 1e-6;
  cfg.min_particle_radius_m = 0.455e-3;  // for the reported Rayleigh time
  cfg.skin_m = 0.2e-3;
  cfg.threads = c.threads;
  auto e = std::make_unique<Engine>(cfg);
  e->add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  e->add_wall(Wall("cylinder", CylinderGeometry{{0, 0, 0}, {0, 0, 1}, 0.010}));
  Rng rng(c.seed);
  InsertRequest req;
  req.count = c.particles;
  insert_random(*e, CylinderRegion{{0, 0, 0.001}, {0, 0, 1}, 0.0093, 0.057}, SizeDistribution::mono(0.91e-3), req, rng);
  return e;
}

double settled_bed_packing_fraction(const Engine& e) {
  double z_top = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) z_top = std::max(z_top, e.position_m(i).z);
  const double z_lo = 0.002, z_hi = z_top - 0.002;
  if (z_hi <= z_lo) return 0.0;
  return probe(e, CylinderRegion{{0, 0, z_lo}, {0, 0, 1}, 0.008, z_hi - z_lo}).packing_fraction;
}

std::unique_ptr<Engine> make_drum(const DrumCase& c) {
  const SizeDistribution sizes = SizeDistribution::powder_a();
  EngineConfig cfg;
  cfg.materials[0].rolling_friction = c.rolling_friction;
  cfg.materials[0].youngs_modulus_pa *= c.stiffness_scale;
  cfg.min_particle_radius_m = 0.5 * sizes.min_diameter_m();
  // The pour from the top of the drum reaches about 1.2 m/s; a wider skin than the settled bed's keeps
  // the lists from being rebuilt every few (long, softened) steps.
  cfg.skin_m = 0.4e-3;
  cfg.threads = c.threads;
  auto e = std::make_unique<Engine>(cfg);
  const double radius_m = 0.5 * c.diameter_m;
  e->add_wall(Wall("shell", CylinderGeometry{{0, 0, 0}, {0, 1, 0}, radius_m, 0.0, c.depth_m}));
  e->add_wall(Wall("back", PlaneGeometry{{0, 0, 0}, {0, 1, 0}}));
  e->add_wall(Wall("front", PlaneGeometry{{0, c.depth_m, 0}, {0, -1, 0}}));
  Rng rng(c.seed);
  InsertRequest req;
  req.mass_kg = c.mass_kg;
  insert_random(*e, CylinderRegion{{0, 0, 0}, {0, 1, 0}, radius_m, c.depth_m}, sizes, req, rng);
  return e;
}

void start_drum(Engine& e, const DrumCase& c) {
  WallMotion m;
  m.rotation_axis = {0, 1, 0};
  m.omega_rad_s = c.rpm * 2.0 * kPi / 60.0;
  for (std::size_t w = 0; w < e.wall_count(); ++w) e.wall(w).set_motion(m);
}

double drum_repose_angle_deg(const Engine& e) {
  double mass = 0.0, x = 0.0, z = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (e.removed(i)) continue;
    const Vec3 p = e.position_m(i);
    mass += e.mass_kg(i);
    x += e.mass_kg(i) * p.x;
    z += e.mass_kg(i) * p.z;
  }
  if (mass <= 0.0) return 0.0;
  return std::abs(std::atan2(x / mass, -z / mass)) * 180.0 / kPi;
}

}  // namespace afsd::dem
