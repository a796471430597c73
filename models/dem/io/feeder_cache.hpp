// The feeder case from the daemon's config, and its settled beds cached as checkpoints: the bed is
// poured once per rig and powder (FeederCase::settled_bed_key) and every operating point starts
// from the cached file.
#pragma once

#include <filesystem>
#include <string>

#include "config/feeder_config.hpp"
#include "models/dem/feeder_case.hpp"

namespace afsd::dem::io {

// The rig: and dem: sections and the powder in use, as one FeederCase; the same config the daemon's
// model uses, so the DEM and the model describe one rig. Throws std::invalid_argument naming the
// field for a rig the DEM cannot build.
FeederCase feeder_case_from_config(const config::FeederConfig& config);

// dem.cache_dir if set, else $CACHE_DIRECTORY (systemd's CacheDirectory=), else
// $XDG_CACHE_HOME/afsd-feeder, else $HOME/.cache/afsd-feeder.
std::filesystem::path default_cache_dir(const config::DemConfig& dem);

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

// One operating point from the settled bed (hooks.cancel also stops a settle on the way).
FeederResult run_feeder_point(const FeederCase& c, const FeederPoint& point, const std::filesystem::path& cache_dir,
                              const FeederHooks& hooks = {});

}  // namespace afsd::dem::io
