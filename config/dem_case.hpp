// The DEM feeder case from the daemon's config: the adapter from config/ to models/dem, so the DEM
// and the reduced-order model describe one rig (rig: and dem: sections and the powder in use).
#pragma once

#include <filesystem>

#include "config/feeder_config.hpp"
#include "models/dem/feeder_case.hpp"

namespace afsd::config {

// Throws std::invalid_argument naming the field for a rig the DEM cannot build.
dem::FeederCase feeder_case_from_config(const FeederConfig& config);

// dem.cache_dir if set, else $CACHE_DIRECTORY (systemd's CacheDirectory=), else
// $XDG_CACHE_HOME/afsd-feeder, else $HOME/.cache/afsd-feeder.
std::filesystem::path default_cache_dir(const DemConfig& dem);

}  // namespace afsd::config
