#include "config/dem_case.hpp"

#include <cstdlib>
#include <stdexcept>

namespace afsd::config {

dem::FeederCase feeder_case_from_config(const FeederConfig& c) {
  dem::FeederRig rig;
  rig.funnel_inner_diameter_mm = c.geometry.funnel_inner_diameter_mm;
  rig.blade_diameter_mm = c.geometry.blade_diameter_mm;
  rig.shaft_diameter_mm = c.geometry.shaft_diameter_mm;
  rig.pitch_mm = c.geometry.pitch_mm;
  rig.blade_thickness_mm = c.geometry.blade_thickness_mm;
  rig.funnel_wall_thickness_mm = c.dem.funnel_wall_thickness_mm;
  rig.screw_bottom_above_outlet_mm = c.dem.screw_bottom_above_outlet_mm;
  rig.blade_turns = c.dem.blade_turns;
  rig.fill_height_mm = c.dem.fill_height_mm;
  rig.outlet = c.dem.outlet == "contracting" ? dem::Outlet::kContracting : dem::Outlet::kStraight;
  rig.contracting_outlet_diameter_mm = c.dem.contracting_outlet_diameter_mm;
  dem::FeederPowder powder;
  powder.name = c.powder.name;
  powder.d10_mm = c.powder.d10_mm;
  powder.d50_mm = c.powder.physics.particle_size_mm;
  powder.d90_mm = c.powder.d90_mm;
  // Table 2 is the paper's only contact material; a powder brings its own density.
  powder.material = dem::table2_material();
  powder.material.density_kg_m3 = c.powder.physics.density_kg_m3;
  dem::FeederSettings s;
  s.duration_s = c.dem.duration_s;
  s.transient_s = c.dem.transient_s;
  s.until_steady = c.dem.until_steady;
  s.steady_window_s = c.dem.steady_window_s;
  s.steady_tolerance_fraction = c.dem.steady_tolerance_fraction;
  s.steady_phi_tolerance = c.dem.steady_phi_tolerance;
  s.phi_jam = c.dem.phi_jam;
  s.removal_downstream_mm = c.dem.removal_downstream_mm;
  s.rayleigh_fraction = c.dem.rayleigh_fraction;
  s.threads = static_cast<int>(c.dem.threads);
  s.max_bed_particles = static_cast<std::size_t>(c.dem.max_bed_particles);
  return dem::FeederCase(rig, powder, s);
}

std::filesystem::path default_cache_dir(const DemConfig& dem) {
  if (!dem.cache_dir.empty()) return dem.cache_dir;
  if (const char* d = std::getenv("CACHE_DIRECTORY"); d != nullptr && *d != '\0') return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d != nullptr && *d != '\0') {
    return std::filesystem::path(d) / "afsd-feeder";
  }
  if (const char* d = std::getenv("HOME"); d != nullptr && *d != '\0') {
    return std::filesystem::path(d) / ".cache" / "afsd-feeder";
  }
  throw std::runtime_error("dem.cache_dir: not set and neither CACHE_DIRECTORY, XDG_CACHE_HOME nor HOME is");
}

}  // namespace afsd::config
