// Settled beds of the feeder case cached as checkpoints: the bed is poured once per rig and powder
// (FeederCase::settled_bed_key) and every operating point starts from the cached file. The case from
// the daemon's config is config/dem_case.hpp.
#pragma once

#include <filesystem>
#include <string>

#include "models/dem/feeder_case.hpp"
#include "models/dem/io/checkpoint.hpp"

namespace afsd::dem::io {

// The cached bed's file name in cache_dir for this case.
std::filesystem::path settled_bed_path(const FeederCase& c, const std::filesystem::path& cache_dir);

// An engine for gap_mm holding the settled bed: loaded from cache_dir when a bed with the case's
// key is there, else poured and settled now and saved (to a temporary file renamed into place, so
// an interrupted run leaves no half-written bed). A cached file that does not load is an error
// (CheckpointError naming the file), never silently replaced.
struct SettledEngine {
  std::unique_ptr<Engine> engine;
  bool settled_now = false;  // false: loaded from the cache
  double settle_s = 0.0;     // wall time of the settle, when settled now
  std::filesystem::path file;
};
// `cancel` set while settling: throws Cancelled and leaves no file.
SettledEngine settled_feeder_engine(const FeederCase& c, double gap_mm, const std::filesystem::path& cache_dir,
                                    const std::atomic<bool>* cancel = nullptr);

// What a particle of this case may be (its size distribution, particle_domain(gap_mm)): the cached
// bed is loaded with these bounds, so a bed of another case or a damaged one is refused by name.
ParticleBounds particle_bounds(const FeederCase& c, double gap_mm);

// One operating point from the settled bed (hooks.cancel also stops a settle on the way).
FeederResult run_feeder_point(const FeederCase& c, const FeederPoint& point, const std::filesystem::path& cache_dir,
                              const FeederHooks& hooks = {});

}  // namespace afsd::dem::io
