#include "models/dem/io/feeder_cache.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <unistd.h>

#include "models/dem/io/checkpoint.hpp"

namespace afsd::dem::io {

namespace {

// FNV-1a, 64 bits: a short, stable file name for a key.
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

FeederCase feeder_case_from_config(const config::FeederConfig& c) {
  FeederRig rig;
  rig.funnel_inner_diameter_mm = c.geometry.funnel_inner_diameter_mm;
  rig.blade_diameter_mm = c.geometry.blade_diameter_mm;
  rig.shaft_diameter_mm = c.geometry.shaft_diameter_mm;
  rig.pitch_mm = c.geometry.pitch_mm;
  rig.blade_thickness_mm = c.geometry.blade_thickness_mm;
  rig.screw_bottom_above_outlet_mm = c.dem.screw_bottom_above_outlet_mm;
  rig.blade_turns = c.dem.blade_turns;
  rig.fill_height_mm = c.dem.fill_height_mm;
  rig.outlet = c.dem.outlet == "contracting" ? Outlet::kContracting : Outlet::kStraight;
  rig.contracting_outlet_diameter_mm = c.dem.contracting_outlet_diameter_mm;
  FeederPowder powder;
  powder.name = c.powder.name;
  powder.d10_mm = c.powder.d10_mm;
  powder.d50_mm = c.powder.physics.particle_size_mm;
  powder.d90_mm = c.powder.d90_mm;
  // Table 2 is the paper's only contact material; a powder brings its own density.
  powder.material = table2_material();
  powder.material.density_kg_m3 = c.powder.physics.density_kg_m3;
  FeederSettings s;
  s.duration_s = c.dem.duration_s;
  s.transient_s = c.dem.transient_s;
  s.phi_jam = c.dem.phi_jam;
  s.removal_margin_mm = c.dem.removal_margin_mm;
  s.threads = static_cast<int>(c.dem.threads);
  return FeederCase(rig, powder, s);
}

std::filesystem::path default_cache_dir(const config::DemConfig& dem) {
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

std::filesystem::path settled_bed_path(const FeederCase& c, const std::filesystem::path& cache_dir) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(fnv1a(c.settled_bed_key())));
  // The checkpoint format version is in the name: a build that writes another format settles its own
  // bed instead of failing on the old one.
  return cache_dir / ("feeder-bed-" + c.powder().name + "-v" + std::to_string(kCheckpointVersion) + "-" + hex + ".ckpt");
}

SettledEngine settled_feeder_engine(const FeederCase& c, double gap_mm, const std::filesystem::path& cache_dir,
                                    const std::atomic<bool>* cancel) {
  SettledEngine out;
  out.file = settled_bed_path(c, cache_dir);
  if (!std::filesystem::exists(out.file)) {
    std::filesystem::create_directories(cache_dir);
    const auto settle_start = std::chrono::steady_clock::now();
    auto bed = c.make_engine(0.0);
    c.settle(*bed, cancel);
    // Written beside the final name and renamed: readers never see a partial file, and two
    // processes settling the same bed at once both end with a complete one.
    const std::filesystem::path tmp = out.file.string() + ".tmp." + std::to_string(::getpid());
    save_checkpoint(*bed, tmp.string());
    std::filesystem::rename(tmp, out.file);
    out.settled_now = true;
    out.settle_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - settle_start).count();
  }
  out.engine = c.make_engine(gap_mm);
  load_checkpoint(*out.engine, out.file.string());
  return out;
}

FeederResult run_feeder_point(const FeederCase& c, const FeederPoint& point, const std::filesystem::path& cache_dir,
                              const FeederHooks& hooks) {
  SettledEngine settled = settled_feeder_engine(c, point.gap_mm, cache_dir, hooks.cancel);
  return c.run(*settled.engine, point, hooks);
}

}  // namespace afsd::dem::io
