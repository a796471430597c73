// The shipped powders, config/powders/<name>.yaml, read through the real loader: tests compute with
// the values the daemon and the tools use, not copies of them.
#pragma once

#include <filesystem>
#include <string>

#include "config/feeder_config.hpp"
#include "models/feeder/feeder_model.hpp"

namespace afsd::test {

inline config::PowderConfig shipped_powder(const std::string& name) {
  return config::load_powder(std::filesystem::path(AFSD_SOURCE_DIR) / "config" / "powders" / (name + ".yaml"));
}

// The feeder model of a shipped powder on the default screw (feeder::ScrewGeometry{}) with the
// powder file's MFR coefficients.
inline feeder::FeederModel shipped_model(const std::string& name) {
  const config::PowderConfig powder = shipped_powder(name);
  return {feeder::ScrewGeometry{}, powder.physics, powder.mfr};
}

}  // namespace afsd::test
