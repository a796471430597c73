#include "models/dem/insertion.hpp"

#include <cmath>
#include <unordered_map>
#include <vector>

namespace afsd::dem {

namespace {

// Hash grid of spheres for the overlap checks of insertion (not the engine's cell list, which only
// exists between steps and does not hold the candidates being placed).
class SphereGrid {
 public:
  explicit SphereGrid(double cell_m) : inv_cell_(1.0 / cell_m) {}
  void add(const Vec3& p, double r) {
    spheres_.push_back({p, r});
    grid_[key(cell(p.x), cell(p.y), cell(p.z))].push_back(spheres_.size() - 1);
  }
  bool overlaps(const Vec3& p, double r) const {
    const long cx = cell(p.x), cy = cell(p.y), cz = cell(p.z);
    for (long dz = -1; dz <= 1; ++dz) {
      for (long dy = -1; dy <= 1; ++dy) {
        for (long dx = -1; dx <= 1; ++dx) {
          const auto it = grid_.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid_.end()) continue;
          for (auto k : it->second) {
            const Vec3 d = spheres_[k].first - p;
            const double rs = spheres_[k].second + r;
            if (dot(d, d) < rs * rs) return true;
          }
        }
      }
    }
    return false;
  }

 private:
  long cell(double v) const { return static_cast<long>(std::floor(v * inv_cell_)); }
  static std::uint64_t key(long x, long y, long z) {
    return (static_cast<std::uint64_t>(x & 0x1FFFFF) << 42) | (static_cast<std::uint64_t>(y & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(z & 0x1FFFFF);
  }
  double inv_cell_;
  std::vector<std::pair<Vec3, double>> spheres_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid_;
};

// Two unit vectors completing the region axis to an orthonormal frame.
void frame(const Vec3& axis, Vec3& u, Vec3& v) {
  const Vec3 helper = std::abs(axis.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  u = normalized(cross(axis, helper));
  v = cross(axis, u);
}

// The existing particles in a grid for overlap checks, with the region's frame.
struct Placement {
  SphereGrid grid;
  Vec3 u, v;
  Placement(const Engine& engine, const CylinderRegion& region, const SizeDistribution& sizes)
      : grid(2.0 * max_radius(engine, sizes)) {
    for (std::size_t i = 0; i < engine.size(); ++i) {
      if (!engine.removed(i)) grid.add(engine.position_m(i), engine.radius_m(i));
    }
    frame(region.axis, u, v);
  }
  static double max_radius(const Engine& engine, const SizeDistribution& sizes) {
    double r_max = 0.5 * sizes.max_diameter_m();
    for (std::size_t i = 0; i < engine.size(); ++i) r_max = std::max(r_max, engine.radius_m(i));
    return r_max;
  }
  // Places the particle when it overlaps nothing; true if placed.
  bool place(Engine& engine, const Vec3& p, double r, const InsertRequest& request, InsertResult& out) {
    if (grid.overlaps(p, r) || (request.blocked && request.blocked(p, r))) return false;
    grid.add(p, r);
    engine.add_particle({p, request.velocity_m_s, {}, r, request.material});
    ++out.count;
    out.mass_kg += engine.mass_kg(engine.size() - 1);
    return true;
  }
};

}  // namespace

InsertResult insert_random(Engine& engine, const CylinderRegion& region, const SizeDistribution& sizes,
                           const InsertRequest& request, Rng& rng) {
  Placement placement(engine, region, sizes);
  InsertResult out;
  while (out.count < request.count && out.mass_kg < request.mass_kg) {
    const double r = 0.5 * sizes.sample_diameter_m(rng);
    const double r_room = region.radius_m - r;
    if (r_room <= 0.0 || region.height_m <= 2.0 * r) break;
    bool placed = false;
    for (std::size_t attempt = 0; attempt < request.attempts_per_particle && !placed; ++attempt) {
      // Uniform in the disc by rejection from its square, uniform along the axis.
      const double a = rng.uniform(-r_room, r_room), b = rng.uniform(-r_room, r_room);
      const double s = rng.uniform(r, region.height_m - r);
      if (a * a + b * b > r_room * r_room) continue;
      placed = placement.place(engine, region.base_center_m + region.axis * s + placement.u * a + placement.v * b, r,
                               request, out);
    }
    if (!placed) break;
  }
  return out;
}

InsertResult insert_lattice(Engine& engine, const CylinderRegion& region, const SizeDistribution& sizes,
                            const InsertRequest& request, Rng& rng) {
  Placement placement(engine, region, sizes);
  InsertResult out;
  const double spacing = 1.01 * sizes.max_diameter_m();
  const double r_max = 0.5 * sizes.max_diameter_m();
  const double room = region.radius_m - r_max;
  if (room <= 0.0 || region.height_m <= 2.0 * r_max) return out;
  // HCP: layers spacing sqrt(2/3) apart, rows sqrt(3)/2 apart, every other row and layer shifted.
  const double row = spacing * std::sqrt(3.0) / 2.0, layer = spacing * std::sqrt(2.0 / 3.0);
  const int half = static_cast<int>(room / row) + 1;
  for (int k = 0; r_max + k * layer <= region.height_m - r_max; ++k) {
    const double s = r_max + k * layer;
    const double shift_a = (k % 2) * 0.5 * spacing, shift_b = (k % 2) * row / 3.0;
    for (int jb = -half; jb <= half; ++jb) {
      const double b = jb * row + shift_b;
      for (int ja = -half - 1; ja <= half + 1; ++ja) {
        if (out.count >= request.count || out.mass_kg >= request.mass_kg) return out;
        const double a = ja * spacing + ((jb % 2) != 0 ? 0.5 * spacing : 0.0) + shift_a;
        if (a * a + b * b > room * room) continue;
        const double r = 0.5 * sizes.sample_diameter_m(rng);
        placement.place(engine, region.base_center_m + region.axis * s + placement.u * a + placement.v * b, r, request,
                        out);
      }
    }
  }
  return out;
}

RegionProbe probe(const Engine& engine, const CylinderRegion& region) {
  RegionProbe out;
  double volume_m3 = 0.0;
  for (std::size_t i = 0; i < engine.size(); ++i) {
    if (engine.removed(i) || !region.contains(engine.position_m(i))) continue;
    const double r = engine.radius_m(i);
    ++out.particles;
    out.mass_kg += engine.mass_kg(i);
    volume_m3 += 4.0 / 3.0 * kPi * r * r * r;
  }
  out.packing_fraction = volume_m3 / region.volume_m3();
  return out;
}

}  // namespace afsd::dem
