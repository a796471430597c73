#include "models/dem/feeder_case.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "models/dem/insertion.hpp"
#include "models/dem/plateau.hpp"

namespace afsd::dem {

namespace {

constexpr double kMm = 1e-3;
constexpr double kGravity_m_s2 = 9.81;
constexpr int kSegmentsPerTurn = 64;  // blade and shaft tessellation around the axis
constexpr int kBladeRadialSegments = 3;
constexpr double kShaftSegmentHeight_m = 2e-3;
constexpr double kFeedZoneHeight_m = 6e-3;  // the top feed drops particles from this layer above the fill
constexpr double kFunnelHeadroom_m = 4e-3;  // funnel wall above the feed zone
constexpr double kCellDiameter_m = 18e-3;   // cells I and II, section 2.2.1
constexpr double kCellIHeight_m = 4e-3, kCellIIHeight_m = 8e-3;
constexpr double kSkin_m = 0.2e-3;
constexpr int kMaxSettleRounds = 6;
constexpr double kSettledRoundFraction = 0.03;  // a pour adding less than this share of the bed is the last

void require(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw std::invalid_argument(field + ": " + problem);
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The screw turns about the z axis through the origin.
WallMotion screw_motion(double omega_rad_s) {
  WallMotion m;
  m.rotation_center_m = {0.0, 0.0, 0.0};
  m.rotation_axis = {0.0, 0.0, 1.0};
  m.omega_rad_s = omega_rad_s;
  return m;
}

// Two triangles of the quad a-b-c-d (counter-clockwise seen from the side the normal points to).
void add_quad(TriangleMesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
}

std::uint32_t add_vertex(TriangleMesh& m, const Vec3& v) {
  m.vertices_m.push_back(v);
  return static_cast<std::uint32_t>(m.vertices_m.size() - 1);
}

// A surface of revolution: the polyline (radius, z) turned about the z axis, segments around. A
// point on the axis (radius 0) is one vertex, joined to the next ring by a fan: repeated vertices
// would make zero-area triangles, whose closest point is 0/0.
void add_revolution(TriangleMesh& m, const std::vector<std::pair<double, double>>& profile, int segments) {
  const auto seg = static_cast<std::uint32_t>(segments);
  std::vector<std::uint32_t> ring_start;
  for (const auto& [r, z] : profile) {
    ring_start.push_back(static_cast<std::uint32_t>(m.vertices_m.size()));
    if (r == 0.0) {
      add_vertex(m, {0.0, 0.0, z});
      continue;
    }
    for (int k = 0; k < segments; ++k) {
      const double a = 2.0 * kPi * k / segments;
      add_vertex(m, {r * std::cos(a), r * std::sin(a), z});
    }
  }
  for (std::size_t j = 0; j + 1 < profile.size(); ++j) {
    const std::uint32_t lo = ring_start[j], hi = ring_start[j + 1];
    const bool lo_axis = profile[j].first == 0.0, hi_axis = profile[j + 1].first == 0.0;
    if (lo_axis && hi_axis) continue;  // a segment along the axis has no surface
    for (std::uint32_t k = 0; k < seg; ++k) {
      const std::uint32_t k1 = (k + 1) % seg;
      if (lo_axis) {
        m.triangles.push_back({lo, hi + k1, hi + k});
      } else if (hi_axis) {
        m.triangles.push_back({lo + k, lo + k1, hi});
      } else {
        add_quad(m, lo + k, lo + k1, hi + k1, hi + k);
      }
    }
  }
}

struct Series {
  double sum = 0.0, min = 1e300, max = -1e300;
  std::size_t n = 0;
  void add(double v) {
    sum += v;
    min = std::min(min, v);
    max = std::max(max, v);
    ++n;
  }
  double mean() const { return n ? sum / static_cast<double>(n) : 0.0; }
  double lowest() const { return n ? min : 0.0; }
  double highest() const { return n ? max : 0.0; }
};

}  // namespace

FeederCase::FeederCase(FeederRig rig, FeederPowder powder, FeederSettings settings)
    : rig_(rig),
      powder_(std::move(powder)),
      settings_(settings),
      sizes_(SizeDistribution::from_quantiles(powder_.d10_mm * kMm, powder_.d50_mm * kMm, powder_.d90_mm * kMm)) {
  const FeederRig& r = rig_;
  require(r.shaft_diameter_mm > 0.0 && r.shaft_diameter_mm < r.blade_diameter_mm, "shaft_diameter_mm",
          num(r.shaft_diameter_mm) + " mm must be in (0, blade_diameter_mm " + num(r.blade_diameter_mm) + " mm)");
  require(r.blade_diameter_mm < r.funnel_inner_diameter_mm, "blade_diameter_mm",
          num(r.blade_diameter_mm) + " mm must be below funnel_inner_diameter_mm " + num(r.funnel_inner_diameter_mm) +
              " mm: the DEM screw must turn clear of the funnel wall");
  require(r.blade_thickness_mm > 0.0 && r.blade_thickness_mm < r.pitch_mm, "blade_thickness_mm",
          num(r.blade_thickness_mm) + " mm must be in (0, pitch_mm " + num(r.pitch_mm) + " mm)");
  require(r.blade_turns > 0.0 && r.blade_turns <= 50.0, "blade_turns", num(r.blade_turns) + " must be in (0, 50]");
  require(r.funnel_wall_thickness_mm > 0.0 && r.funnel_wall_thickness_mm <= 20.0, "funnel_wall_thickness_mm",
          num(r.funnel_wall_thickness_mm) + " mm must be in (0, 20] mm");
  require(r.screw_bottom_above_outlet_mm >= 0.0, "screw_bottom_above_outlet_mm", "must be >= 0 mm");
  require(r.fill_height_mm > r.screw_bottom_above_outlet_mm, "fill_height_mm",
          num(r.fill_height_mm) + " mm must exceed screw_bottom_above_outlet_mm " +
              num(r.screw_bottom_above_outlet_mm) + " mm");
  if (r.outlet == Outlet::kContracting) {
    require(r.screw_bottom_above_outlet_mm > 0.0, "screw_bottom_above_outlet_mm",
            "must be > 0 mm for the contracting outlet, which narrows below the screw");
    require(r.contracting_outlet_diameter_mm > 2.0 * powder_.d90_mm &&
                r.contracting_outlet_diameter_mm <= r.funnel_inner_diameter_mm,
            "contracting_outlet_diameter_mm",
            num(r.contracting_outlet_diameter_mm) + " mm must be in (2 d90 = " + num(2.0 * powder_.d90_mm) +
                ", funnel_inner_diameter_mm " + num(r.funnel_inner_diameter_mm) + "] mm");
  }
  const FeederSettings& s = settings_;
  require(s.duration_s > 0.0, "duration_s", "must be > 0 s");
  require(s.transient_s >= 0.0 && s.transient_s < s.duration_s, "transient_s",
          num(s.transient_s) + " s must be in [0, duration_s " + num(s.duration_s) + " s)");
  require(s.phi_jam > 0.0 && s.phi_jam < 0.75, "phi_jam", num(s.phi_jam) + " must be in (0, 0.75)");
  require(s.sample_interval_s > 0.0 && s.feed_interval_s > 0.0, "sample_interval_s", "intervals must be > 0 s");
  require(s.removal_downstream_mm > 0.0 && s.removal_downstream_mm <= 100.0, "removal_downstream_mm",
          num(s.removal_downstream_mm) + " mm must be in (0, 100] mm");
  require(s.steady_window_s > 0.0 && (!s.until_steady || 2.0 * s.steady_window_s <= s.duration_s - s.transient_s),
          "steady_window_s",
          num(s.steady_window_s) + " s must be in (0, (duration_s - transient_s) / 2 = " +
              num(0.5 * (s.duration_s - s.transient_s)) + " s]: the plateau rule compares two windows");
  require(s.steady_window_s >= s.sample_interval_s, "steady_window_s",
          num(s.steady_window_s) + " s must cover at least one probe sample (" + num(s.sample_interval_s) + " s)");
  require(s.steady_tolerance_fraction > 0.0 && s.steady_tolerance_fraction < 1.0, "steady_tolerance_fraction",
          num(s.steady_tolerance_fraction) + " must be in (0, 1)");
  require(s.steady_phi_tolerance > 0.0 && s.steady_phi_tolerance < 0.1, "steady_phi_tolerance",
          num(s.steady_phi_tolerance) + " must be in (0, 0.1)");
  require(s.loaded_particle_force_n > 0.0, "loaded_particle_force_n", "must be > 0 N");
  require(s.settle_time_s > 0.0, "settle_time_s", "must be > 0 s");
  require(s.threads >= 1, "threads", "must be >= 1");
}

double FeederCase::funnel_radius_m(double z_m) const {
  const double r_i = 0.5 * rig_.funnel_inner_diameter_mm * kMm;
  if (rig_.outlet == Outlet::kStraight) return r_i;
  const double r_o = 0.5 * rig_.contracting_outlet_diameter_mm * kMm;
  const double z_sb = rig_.screw_bottom_above_outlet_mm * kMm;
  return z_m >= z_sb ? r_i : r_o + (r_i - r_o) * std::max(0.0, z_m) / z_sb;
}

FeederCase::Box FeederCase::particle_domain(double gap_mm) const {
  const double r_m = kStrayRadiusFactor * funnel_outer_radius_m();
  const double z_top_m = rig_.fill_height_mm * kMm + kFeedZoneHeight_m + kFunnelHeadroom_m + sizes_.max_diameter_m();
  return {{-r_m, -r_m, -gap_mm * kMm - kBelowBase_m}, {r_m, r_m, z_top_m}};
}

double FeederCase::funnel_outer_radius_m() const {
  return (0.5 * rig_.funnel_inner_diameter_mm + rig_.funnel_wall_thickness_mm) * kMm;
}

CylinderRegion FeederCase::cell_1(double gap_mm) const {
  const double z_sb = rig_.screw_bottom_above_outlet_mm * kMm;
  const double bottom_m = std::max(z_sb - kCellIHeight_m, -gap_mm * kMm);
  double diameter_m = kCellDiameter_m;
  if (rig_.outlet == Outlet::kContracting) {
    diameter_m = (rig_.contracting_outlet_diameter_mm - rig_.funnel_inner_diameter_mm) * kMm + kCellDiameter_m;
  }
  return {{0.0, 0.0, bottom_m}, {0.0, 0.0, 1.0}, 0.5 * diameter_m, z_sb - bottom_m};
}

CylinderRegion FeederCase::cell_2() const {
  return {{0.0, 0.0, rig_.screw_bottom_above_outlet_mm * kMm}, {0.0, 0.0, 1.0}, 0.5 * kCellDiameter_m, kCellIIHeight_m};
}

double FeederCase::cell_2_free_volume_m3() const {
  const double r_s = 0.5 * rig_.shaft_diameter_mm * kMm, r_b = 0.5 * rig_.blade_diameter_mm * kMm;
  const double p = rig_.pitch_mm * kMm, t = rig_.blade_thickness_mm * kMm;
  // The shaft fills r_s over the cell's height; the blade, a helical slab t thick (axially) between
  // r_s and r_b, fills pi (r_b^2 - r_s^2) t of every pitch of its length, so the share of the cell's
  // height it spans (blade from the screw's bottom end up blade_turns pitches, plus its thickness).
  const double h = kCellIIHeight_m;
  const double blade_h = std::min(h, rig_.blade_turns * p + t);
  const double screw_m3 = kPi * r_s * r_s * h + kPi * (r_b * r_b - r_s * r_s) * t * blade_h / p;
  return cell_2().volume_m3() - screw_m3;
}

// Conservative test for placing a sphere: true when it would cut the funnel wall, the outlet plane
// (the closed outlet of the settling), the shaft or the blade (screw at its reference angle).
bool FeederCase::inside_solid(const Vec3& c, double r) const {
  const double rho = std::sqrt(c.x * c.x + c.y * c.y);
  if (c.z - r < 0.0) return true;
  if (rho + r > std::min(funnel_radius_m(c.z - r), funnel_radius_m(c.z + r))) return true;
  const double z_sb = rig_.screw_bottom_above_outlet_mm * kMm;
  const double r_s = 0.5 * rig_.shaft_diameter_mm * kMm, r_b = 0.5 * rig_.blade_diameter_mm * kMm;
  if (c.z + r <= z_sb) return false;
  if (rho - r < r_s) return true;  // shaft and its bottom cap
  if (rho - r >= r_b) return false;
  const double p = rig_.pitch_mm * kMm, t = rig_.blade_thickness_mm * kMm;
  const double theta_max = 2.0 * kPi * rig_.blade_turns;
  // The sphere spans about r / rho of angle; the blade's slab is tilted, so widen the radius a little.
  const double reach = 1.1 * r + 1e-5;
  const double span = std::min(kPi, r / std::max(rho, 1e-9));
  const double theta_c = std::atan2(c.y, c.x);
  for (int sample = -2; sample <= 2; ++sample) {
    double theta = theta_c + 0.5 * span * sample;
    theta -= 2.0 * kPi * std::floor(theta / (2.0 * kPi));  // [0, 2 pi)
    for (double th = theta; th <= theta_max; th += 2.0 * kPi) {
      const double z_low = z_sb + p * th / (2.0 * kPi);  // blade underside at this angle
      if (c.z + reach > z_low && c.z - reach < z_low + t) return true;
    }
  }
  return false;
}

TriangleMesh FeederCase::screw_mesh() const {
  TriangleMesh m;
  const double z_sb = rig_.screw_bottom_above_outlet_mm * kMm;
  const double r_s = 0.5 * rig_.shaft_diameter_mm * kMm, r_b = 0.5 * rig_.blade_diameter_mm * kMm;
  const double p = rig_.pitch_mm * kMm, t = rig_.blade_thickness_mm * kMm;
  const double z_top = rig_.fill_height_mm * kMm + kFeedZoneHeight_m + kFunnelHeadroom_m;

  // Shaft: a tube from the screw's bottom end to the funnel top, closed at the bottom.
  std::vector<std::pair<double, double>> shaft{{0.0, z_sb}};
  const int rings = std::max(1, static_cast<int>(std::ceil((z_top - z_sb) / kShaftSegmentHeight_m)));
  for (int j = 0; j <= rings; ++j) shaft.emplace_back(r_s, z_sb + (z_top - z_sb) * j / rings);
  add_revolution(m, shaft, kSegmentsPerTurn);

  // Blade: a right-handed helicoid slab (underside z = z_sb + p theta / 2 pi, thickness t) between
  // the shaft and D_b. Turning at omega > 0 about +z, it moves down at any fixed angle: it feeds.
  const int steps = std::max(2, static_cast<int>(std::ceil(rig_.blade_turns * kSegmentsPerTurn)));
  const double theta_max = 2.0 * kPi * rig_.blade_turns;
  const int nr = kBladeRadialSegments;
  auto vid = [&](int k, int j, int face) {  // face 0 underside, 1 top
    return static_cast<std::uint32_t>((k * (nr + 1) + j) * 2 + face);
  };
  const auto base = static_cast<std::uint32_t>(m.vertices_m.size());
  for (int k = 0; k <= steps; ++k) {
    const double th = theta_max * k / steps;
    const double z = z_sb + p * th / (2.0 * kPi);
    for (int j = 0; j <= nr; ++j) {
      const double rr = r_s + (r_b - r_s) * j / nr;
      add_vertex(m, {rr * std::cos(th), rr * std::sin(th), z});
      add_vertex(m, {rr * std::cos(th), rr * std::sin(th), z + t});
    }
  }
  for (int k = 0; k < steps; ++k) {
    for (int j = 0; j < nr; ++j) {
      add_quad(m, base + vid(k, j, 0), base + vid(k, j + 1, 0), base + vid(k + 1, j + 1, 0), base + vid(k + 1, j, 0));
      add_quad(m, base + vid(k, j, 1), base + vid(k + 1, j, 1), base + vid(k + 1, j + 1, 1), base + vid(k, j + 1, 1));
    }
    add_quad(m, base + vid(k, nr, 0), base + vid(k, nr, 1), base + vid(k + 1, nr, 1), base + vid(k + 1, nr, 0));
  }
  for (int j = 0; j < nr; ++j) {  // the two ends of the blade
    add_quad(m, base + vid(0, j, 0), base + vid(0, j, 1), base + vid(0, j + 1, 1), base + vid(0, j + 1, 0));
    add_quad(m, base + vid(steps, j, 0), base + vid(steps, j + 1, 0), base + vid(steps, j + 1, 1),
             base + vid(steps, j, 1));
  }
  return m;
}

TriangleMesh FeederCase::funnel_mesh() const {
  TriangleMesh m;
  const double z_top = rig_.fill_height_mm * kMm + kFeedZoneHeight_m + kFunnelHeadroom_m;
  const double r_o = funnel_outer_radius_m();
  // One surface of revolution, so the mesh's edge and vertex contacts at the outlet's corners count
  // once: the outer wall down to the outlet, the annular bottom face inwards, then the inner wall up
  // (through the cone of the contracting outlet).
  std::vector<std::pair<double, double>> profile{{r_o, kOuterWallHeight_mm * kMm}, {r_o, 0.0}};
  if (rig_.outlet == Outlet::kContracting) {
    const double z_sb = rig_.screw_bottom_above_outlet_mm * kMm;
    for (int j = 0; j <= 4; ++j) profile.emplace_back(funnel_radius_m(z_sb * j / 4), z_sb * j / 4);
  } else {
    profile.emplace_back(funnel_radius_m(0.0), 0.0);
  }
  profile.emplace_back(funnel_radius_m(z_top), z_top);
  // Tall faces span many cells of the engine's grid; rings every 2 mm keep the triangles compact.
  std::vector<std::pair<double, double>> fine{profile.front()};
  for (std::size_t j = 1; j < profile.size(); ++j) {
    const auto [r0, z0] = profile[j - 1];
    const auto [r1, z1] = profile[j];
    const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(r1 - r0, z1 - z0) / kShaftSegmentHeight_m)));
    for (int q = 1; q <= n; ++q) fine.emplace_back(r0 + (r1 - r0) * q / n, z0 + (z1 - z0) * q / n);
  }
  add_revolution(m, fine, 2 * kSegmentsPerTurn);
  return m;
}

std::unique_ptr<Engine> FeederCase::make_engine(double gap_mm) const {
  require(gap_mm >= 0.0 && gap_mm <= 50.0, "gap_mm", num(gap_mm) + " mm must be in [0, 50] mm");
  EngineConfig cfg;
  Material material = powder_.material;
  cfg.materials = {material};
  cfg.rayleigh_fraction = settings_.rayleigh_fraction;
  cfg.min_particle_radius_m = 0.5 * sizes_.min_diameter_m();
  cfg.skin_m = kSkin_m;
  cfg.threads = settings_.threads;
  auto e = std::make_unique<Engine>(cfg);
  e->add_wall(Wall("base", PlaneGeometry{{0.0, 0.0, -gap_mm * kMm}, {0.0, 0.0, 1.0}}));
  e->add_wall(Wall("funnel", funnel_mesh()));
  e->add_wall(Wall("screw", screw_mesh(), screw_motion(0.0)));
  return e;
}

double FeederCase::estimated_bed_particles() const {
  constexpr double kPackingFraction = 0.6;
  const double fill_m = rig_.fill_height_mm * kMm;
  const double r_m = funnel_radius_m(fill_m);
  return kPackingFraction * kPi * r_m * r_m * fill_m / sizes_.mean_particle_volume_m3();
}

void FeederCase::check_bed_size() const {
  if (const double estimated = estimated_bed_particles();
      estimated > static_cast<double>(settings_.max_bed_particles)) {
    throw BedTooLarge("max_bed_particles: powder " + powder_.name + " (D50 " + num(powder_.d50_mm) +
                      " mm) needs about " + num(std::round(estimated)) + " particles for a " +
                      num(rig_.fill_height_mm) + " mm bed, more than dem.max_bed_particles " +
                      std::to_string(settings_.max_bed_particles) + " allows");
  }
}

void FeederCase::settle(Engine& e, const std::atomic<bool>* cancel) const {
  require(e.size() == 0, "settle", "needs an engine without particles");
  check_bed_size();
  Rng rng(settings_.seed);
  const double fill_m = rig_.fill_height_mm * kMm;
  const CylinderRegion bed{{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, funnel_radius_m(fill_m), fill_m};
  InsertRequest request;
  request.material = 0;
  request.blocked = [this](const Vec3& c, double r) { return inside_solid(c, r); };
  const auto steps = static_cast<std::uint64_t>(std::ceil(settings_.settle_time_s / e.dt_s()));
  // Settling takes minutes: run it in chunks so a shutdown need not wait for it.
  auto run_cancellable = [&](std::uint64_t total) {
    constexpr std::uint64_t kChunkSteps = 1000;
    for (std::uint64_t done = 0; done < total; done += kChunkSteps) {
      if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) throw Cancelled("settle: cancelled");
      e.run(std::min(kChunkSteps, total - done));
    }
  };
  // Each round fills the room the last one's settling left, until a round adds little: the settled
  // bed then reaches the fill level.
  for (int round = 0; round < kMaxSettleRounds; ++round) {
    const std::size_t before = e.size();
    const std::size_t added = insert_lattice(e, bed, sizes_, request, rng).count;
    run_cancellable(steps);
    if (static_cast<double>(added) < kSettledRoundFraction * static_cast<double>(before)) break;
  }
  e.remove_particles_if([&](std::size_t i) { return e.position_m(i).z > fill_m; });
  run_cancellable(steps / 2);
}

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::kSteady: return "steady";
    case StopReason::kDuration: return "duration";
    case StopReason::kCancelled: return "cancelled";
  }
  return "?";
}

FeederResult FeederCase::run(Engine& e, const FeederPoint& point, const FeederHooks& hooks) const {
  require(std::isfinite(point.u_mm_s) && point.u_mm_s >= 0.0 && point.u_mm_s <= 1000.0, "u_mm_s",
          num(point.u_mm_s) + " mm/s must be in [0, 1000] mm/s");
  require(std::isfinite(point.omega_rpm) && std::abs(point.omega_rpm) <= 3000.0, "omega_rpm",
          num(point.omega_rpm) + " rpm must be in [-3000, 3000] rpm");
  const auto* base = std::get_if<PlaneGeometry>(&e.wall(kBaseWall).geometry());
  require(base != nullptr && std::abs(base->point_m.z + point.gap_mm * kMm) < 1e-12, "gap_mm",
          num(point.gap_mm) + " mm is not the gap this engine was built for (make_engine(gap_mm))");

  const auto t0 = std::chrono::steady_clock::now();
  const double dt = e.dt_s();
  const double r_i = 0.5 * rig_.funnel_inner_diameter_mm * kMm;
  const double r_o = funnel_outer_radius_m();
  const double x_remove_m = -(r_o + settings_.removal_downstream_mm * kMm);
  const double r_stray_m = kStrayRadiusFactor * r_o;  // a particle thrown this far from the axis is taken out too
  const double z_base_m = -point.gap_mm * kMm;
  const double fill_m = rig_.fill_height_mm * kMm;
  const double omega_rad_s = point.omega_rpm * 2.0 * kPi / 60.0;
  WallMotion base_motion;
  base_motion.surface_velocity_m_s = {-point.u_mm_s * kMm, 0.0, 0.0};
  e.wall(kBaseWall).set_motion(base_motion);
  e.wall(kScrewWall).set_motion(screw_motion(omega_rad_s));

  const CylinderRegion cell1 = cell_1(point.gap_mm);
  const CylinderRegion cell2 = cell_2();
  const double cell2_free_m3 = cell_2_free_volume_m3();
  const CylinderRegion feed_zone{{0.0, 0.0, fill_m}, {0.0, 0.0, 1.0}, funnel_radius_m(fill_m), kFeedZoneHeight_m};

  // The bed as it starts: its weight normalises the base force (Fig. 12), its count in the funnel is
  // what the top feed keeps.
  double weight_n = 0.0;
  std::size_t funnel_target = 0;
  auto in_funnel = [r_i](const Vec3& x) { return x.z > 0.0 && x.x * x.x + x.y * x.y < r_i * r_i; };
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (e.removed(i)) continue;
    weight_n += e.mass_kg(i) * kGravity_m_s2;
    funnel_target += in_funnel(e.position_m(i)) ? 1 : 0;
  }
  require(weight_n > 0.0, "engine", "holds no settled bed");

  FeederResult out;
  out.point = point;
  out.dt_s = dt;
  out.transient_s = settings_.transient_s;
  out.bed_weight_n = weight_n;
  const auto sample_steps =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(settings_.sample_interval_s / dt)));
  const auto total_steps = static_cast<std::uint64_t>(std::ceil(settings_.duration_s / dt));
  const auto feed_every =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(settings_.feed_interval_s / dt)));
  const auto snapshot_every =
      hooks.snapshot_every_s > 0.0
          ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(hooks.snapshot_every_s / dt)))
          : 0;
  const double sample_s = static_cast<double>(sample_steps) * dt;
  PlateauRule plateau(static_cast<std::size_t>(std::max(1.0, std::round(settings_.steady_window_s / sample_s))),
                      sample_s, {settings_.steady_tolerance_fraction, settings_.steady_phi_tolerance});
  std::vector<FeederSample> measured;  // the samples after the transient
  FeederSample before_measuring;       // the last sample of the transient (time and delivered mass)
  std::vector<std::uint8_t> counted;   // by particle id: already counted as delivered
  double delivered_kg = 0.0, particle_steps = 0.0;
  Rng rng(settings_.seed ^ 0x9E3779B97F4A7C15ull);
  InsertRequest feed;
  const double sign = point.omega_rpm < 0.0 ? -1.0 : 1.0;
  auto count_delivered = [&](std::size_t i) {
    const std::uint64_t id = e.id(i);
    if (id >= counted.size()) counted.resize(id + 1024, 0);
    if (counted[id]) return;
    counted[id] = 1;
    delivered_kg += e.mass_kg(i);
  };

  if (hooks.on_snapshot && snapshot_every > 0) hooks.on_snapshot(e, 0.0);
  std::uint64_t done = 0;
  out.stopped_by = StopReason::kDuration;
  while (done < total_steps) {
    if (hooks.cancel != nullptr && hooks.cancel->load(std::memory_order_relaxed)) {
      out.cancelled = true;
      out.stopped_by = StopReason::kCancelled;
      break;
    }
    const std::uint64_t n = std::min(sample_steps, total_steps - done);
    e.wall(kBaseWall).reset_load();
    e.wall(kScrewWall).reset_load();
    particle_steps += static_cast<double>(e.size()) * static_cast<double>(n);
    e.run(n);
    done += n;
    const double t = static_cast<double>(done) * dt;

    FeederSample sample;
    sample.time_s = t;
    const std::vector<double> max_force_n = e.max_contact_normal_force_n();  // before any removal
    for (std::size_t i = 0; i < e.size(); ++i) {
      sample.loaded_particles += max_force_n[i] > settings_.loaded_particle_force_n ? 1 : 0;
    }
    // Delivered powder: below the outlet and out of the funnel's footprint downstream, counted once;
    // taken out removal_downstream_mm further on (or anywhere once it strays far from the funnel).
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (e.removed(i)) continue;
      const Vec3 x = e.position_m(i);
      if (x.z < 0.0 && x.x < -r_o) count_delivered(i);
    }
    e.remove_particles_if([&](std::size_t i) {
      const Vec3 x = e.position_m(i);
      const bool out_of_case =
          x.x < x_remove_m || x.z < z_base_m - kBelowBase_m || x.x * x.x + x.y * x.y > r_stray_m * r_stray_m;
      if (out_of_case && x.z < 0.0) count_delivered(i);
      return out_of_case;
    });

    sample.phi_cell1 = probe(e, cell1).packing_fraction;
    const RegionProbe cell2_probe = probe(e, cell2);
    sample.phi_cell2 = cell2_probe.packing_fraction;
    const double base_steps = static_cast<double>(std::max<std::uint64_t>(1, e.wall(kBaseWall).load_steps()));
    const double screw_steps = static_cast<double>(std::max<std::uint64_t>(1, e.wall(kScrewWall).load_steps()));
    sample.base_force_ratio = -e.wall(kBaseWall).force_n().z / base_steps / weight_n;
    sample.screw_torque_n_m = -sign * e.wall(kScrewWall).torque_nm().z / screw_steps;
    sample.delivered_g = delivered_kg * 1e3;
    sample.particles = e.size();
    bool steady = false;
    if (t > settings_.transient_s) {
      measured.push_back(sample);
      steady = plateau.add(sample.phi_cell1, sample.base_force_ratio, sample.delivered_g);
    } else {
      before_measuring = sample;
    }
    if (done % feed_every < n) {
      std::size_t in_funnel_now = 0;
      for (std::size_t i = 0; i < e.size(); ++i) in_funnel_now += (!e.removed(i) && in_funnel(e.position_m(i))) ? 1 : 0;
      if (in_funnel_now < funnel_target) {
        // The screw has turned: test candidates in its reference pose.
        const Wall& screw = e.wall(kScrewWall);
        feed.count = funnel_target - in_funnel_now;
        feed.attempts_per_particle = 50;
        feed.blocked = [&](const Vec3& c, double r) { return inside_solid(screw.to_reference(c), r); };
        insert_random(e, feed_zone, sizes_, feed, rng);
      }
    }
    if (hooks.on_snapshot && snapshot_every > 0 && done % snapshot_every < n) hooks.on_snapshot(e, t);
    if (hooks.on_sample) hooks.on_sample(sample);
    if (hooks.on_progress) {
      const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      hooks.on_progress(t, settings_.duration_s, wall_s > 0.0 ? particle_steps / wall_s : 0.0);
    }
    if (steady && settings_.until_steady) {
      out.stopped_by = StopReason::kSteady;
      break;
    }
  }

  // The averaging window: the two plateau windows when steady, else the whole measured span.
  const std::size_t end = measured.size();
  const std::size_t begin = out.stopped_by == StopReason::kSteady ? end - 2 * plateau.window_samples() : 0;
  const FeederSample& origin = begin == 0 ? before_measuring : measured[begin - 1];
  Series phi_1, phi_2, base_ratio, torque, loaded;
  for (std::size_t k = begin; k < end; ++k) {
    const FeederSample& m = measured[k];
    phi_1.add(m.phi_cell1);
    phi_2.add(m.phi_cell2);
    base_ratio.add(m.base_force_ratio);
    torque.add(m.screw_torque_n_m);
    loaded.add(static_cast<double>(m.loaded_particles));
  }
  out.steps = done;
  out.averaged_from_s = origin.time_s;
  out.averaged_to_s = end > 0 ? measured.back().time_s : origin.time_s;
  out.measured_s = out.averaged_to_s - out.averaged_from_s;
  out.outflow_g = end > 0 ? measured.back().delivered_g - origin.delivered_g : 0.0;
  out.mfr_g_s = out.measured_s > 0.0 ? out.outflow_g / out.measured_s : 0.0;
  const double d_i = rig_.funnel_inner_diameter_mm * kMm, d_s = rig_.shaft_diameter_mm * kMm;
  const double rho = powder_.material.density_kg_m3;
  // Eq. (14): MFR / (pi/4 rho_p (D_i^2 - D_s^2)), kg/s over kg/m -> m/s -> mm/s.
  out.nmfr_mm_s = out.mfr_g_s * 1e-3 / (0.25 * kPi * rho * (d_i * d_i - d_s * d_s)) * 1e3;
  // Eq. (12) with U_particle = U and phi_th = 0.5, as a mass rate: kg/s -> g/s.
  constexpr double kPhiTh = 0.5;
  const double effective_gap_m = std::max(0.0, (point.gap_mm - powder_.d50_mm) * kMm);
  out.mfr_eq12_g_s = rho * point.u_mm_s * kMm * effective_gap_m * d_i * kPhiTh * 1e3;
  out.cell1_volume_mm3 = cell1.volume_m3() * 1e9;
  out.cell2_volume_mm3 = cell2.volume_m3() * 1e9;
  out.cell2_free_volume_mm3 = cell2_free_m3 * 1e9;
  out.phi_cell1_mean = phi_1.mean();
  out.phi_cell1_min = phi_1.lowest();
  out.phi_cell1_max = phi_1.highest();
  out.phi_cell2_mean = phi_2.mean();
  out.phi_cell2_min = phi_2.lowest();
  out.phi_cell2_max = phi_2.highest();
  out.phi_cell2_free_mean = phi_2.mean() * cell2.volume_m3() / cell2_free_m3;
  out.base_force_ratio_mean = base_ratio.mean();
  out.base_force_ratio_max = base_ratio.highest();
  out.base_force_n_mean = out.base_force_ratio_mean * weight_n;
  out.base_force_n_max = out.base_force_ratio_max * weight_n;
  out.screw_torque_n_m_mean = torque.mean();
  out.loaded_particles_mean = loaded.mean();
  out.loaded_particles_max = static_cast<std::size_t>(loaded.highest());
  out.jammed = out.phi_cell1_mean > settings_.phi_jam;
  out.particles = 0;
  for (std::size_t i = 0; i < e.size(); ++i) out.particles += e.removed(i) ? 0 : 1;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.particle_steps_per_s = out.wall_s > 0.0 ? particle_steps / out.wall_s : 0.0;
  return out;
}

std::string FeederCase::settled_bed_key() const {
  std::ostringstream k;
  k << "feeder-bed-v2 D_i " << num(rig_.funnel_inner_diameter_mm) << " D_b " << num(rig_.blade_diameter_mm) << " D_s "
    << num(rig_.shaft_diameter_mm) << " p " << num(rig_.pitch_mm) << " t_s " << num(rig_.blade_thickness_mm) << " wall "
    << num(rig_.funnel_wall_thickness_mm) << " screw_bottom " << num(rig_.screw_bottom_above_outlet_mm) << " turns "
    << num(rig_.blade_turns) << " fill " << num(rig_.fill_height_mm) << " outlet "
    << (rig_.outlet == Outlet::kStraight ? "straight" : "contracting");
  if (rig_.outlet == Outlet::kContracting) k << " outlet_d " << num(rig_.contracting_outlet_diameter_mm);
  // The tessellation too: a bed cached against other meshes would not load (their triangle counts differ).
  k << " screw_triangles " << screw_mesh().triangles.size() << " funnel_triangles " << funnel_mesh().triangles.size();
  const Material& m = powder_.material;
  k << " powder " << powder_.name << " d " << num(powder_.d10_mm) << " " << num(powder_.d50_mm) << " "
    << num(powder_.d90_mm) << " rho " << num(m.density_kg_m3) << " E " << num(m.youngs_modulus_pa) << " nu "
    << num(m.poisson_ratio) << " mu " << num(m.friction) << " e " << num(m.restitution) << " mu_r "
    << num(m.rolling_friction) << " c_r " << num(m.rolling_stiffness_prefactor) << " eta_r "
    << num(m.rolling_damping_ratio) << " rayleigh " << num(settings_.rayleigh_fraction) << " settle "
    << num(settings_.settle_time_s) << " seed " << settings_.seed;
  return k.str();
}

}  // namespace afsd::dem
