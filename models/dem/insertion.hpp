// Regions, particle insertion without overlap, and region probes (Eq. 10). The feeder case tops the
// funnel up with insert_random() and counts outflow with Engine::remove_particles_if().
#pragma once

#include <cstddef>
#include <functional>
#include <limits>

#include "models/dem/engine.hpp"
#include "models/dem/size_distribution.hpp"

namespace afsd::dem {

// A solid cylinder: base centre, unit axis, radius, height along the axis.
struct CylinderRegion {
  Vec3 base_center_m;
  Vec3 axis{0, 0, 1};
  double radius_m = 0.0;
  double height_m = 0.0;

  bool contains(const Vec3& p) const {
    const Vec3 rel = p - base_center_m;
    const double s = dot(rel, axis);
    const Vec3 radial = rel - s * axis;
    return s >= 0.0 && s <= height_m && dot(radial, radial) <= radius_m * radius_m;
  }
  double volume_m3() const { return kPi * radius_m * radius_m * height_m; }
};

// Insertion stops at whichever comes first: count particles, mass_kg inserted, or a particle that
// finds no room in attempts_per_particle tries (with neither limit set, the region is filled).
struct InsertRequest {
  std::size_t count = std::numeric_limits<std::size_t>::max();
  double mass_kg = std::numeric_limits<double>::infinity();
  int material = 0;
  Vec3 velocity_m_s;
  std::size_t attempts_per_particle = 1000;  // random tries before giving up (region full)
  // Candidates for which this is true (centre, radius) are rejected: how a case keeps particles out
  // of its walls (insertion itself only checks particles).
  std::function<bool(const Vec3& centre_m, double radius_m)> blocked;
};

struct InsertResult {
  std::size_t count = 0;
  double mass_kg = 0.0;
};

// Random sequential placement of whole spheres inside the region, overlapping neither each other nor
// the particles already in the engine (as LIGGGHTS' insert/pack with overlapcheck and all_in).
InsertResult insert_random(Engine& engine, const CylinderRegion& region, const SizeDistribution& sizes,
                           const InsertRequest& request, Rng& rng);

// Placement on a hexagonal close-packed lattice of spacing max diameter (packing fraction about 0.5
// for a narrow distribution, against about 0.35 for random placement), so a poured bed has little
// left to settle. Lattice sites overlapping existing particles or blocked are skipped; each site gets
// a diameter drawn from the distribution; attempts_per_particle is not used.
InsertResult insert_lattice(Engine& engine, const CylinderRegion& region, const SizeDistribution& sizes,
                            const InsertRequest& request, Rng& rng);

struct RegionProbe {
  std::size_t particles = 0;
  double mass_kg = 0.0;
  double packing_fraction = 0.0;  // Eq. (10): sum of V_p of particles centred in the cell / V_cell
};
RegionProbe probe(const Engine& engine, const CylinderRegion& region);

}  // namespace afsd::dem
