#include "models/dem/io/feeder_cache.hpp"

#include <unistd.h>
#include <chrono>
#include <cstdio>
#include <stdexcept>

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

std::filesystem::path settled_bed_path(const FeederCase& c, const std::filesystem::path& cache_dir) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(fnv1a(c.settled_bed_key())));
  // The checkpoint format version is in the name: a build that writes another format settles its own
  // bed instead of failing on the old one.
  return cache_dir /
         ("feeder-bed-" + c.powder().name + "-v" + std::to_string(kCheckpointVersion) + "-" + hex + ".ckpt");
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
  load_checkpoint(*out.engine, out.file.string(), particle_bounds(c, gap_mm));
  return out;
}

ParticleBounds particle_bounds(const FeederCase& c, double gap_mm) {
  ParticleBounds b;
  b.min_radius_m = 0.5 * c.sizes().min_diameter_m();
  b.max_radius_m = 0.5 * c.sizes().max_diameter_m();
  const FeederCase::Box domain = c.particle_domain(gap_mm);
  b.domain_min_m = domain.min_m;
  b.domain_max_m = domain.max_m;
  return b;
}

FeederResult run_feeder_point(const FeederCase& c, const FeederPoint& point, const std::filesystem::path& cache_dir,
                              const FeederHooks& hooks) {
  SettledEngine settled = settled_feeder_engine(c, point.gap_mm, cache_dir, hooks.cancel);
  return c.run(*settled.engine, point, hooks);
}

}  // namespace afsd::dem::io
