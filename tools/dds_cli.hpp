// Command-line options the DDS tools share: which domain and profile to join. Without --domain-id the
// tools read the daemon's config (dds.domain_id, dds.profile_file), so they meet the daemon by default.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "config/feeder_config.hpp"
#include "dds/topics.hpp"

namespace afsd::tools {

struct DdsCliOptions {
  std::string config_file = config::default_config_path().string();
  std::optional<long> domain_id;
  std::optional<std::string> profile_file;
  bool ros2_naming = false;
};

struct DdsTarget {
  long domain_id = 0;
  std::string profile_file;
  dds::Naming naming = dds::Naming::kAfsd;
};

inline void add_dds_options(CLI::App& app, DdsCliOptions& options) {
  app.add_option("--config", options.config_file, "daemon config to take the domain ID and profile from")
      ->capture_default_str();
  app.add_option("--domain-id", options.domain_id, "DDS domain ID (overrides the config)")->check(CLI::Range(0, 232));
  app.add_option("--profile-file", options.profile_file,
                 "Fast DDS XML profile with an \"afsd_participant\" profile (overrides the config; \"\" for none)");
  app.add_flag("--ros2-naming", options.ros2_naming,
               "ROS 2 topic and type names (rt/afsd/...; with --domain-id, which skips the config's dds.ros2_naming)");
}

// Throws config::ConfigError when the config is needed and does not load.
inline DdsTarget resolve_dds_target(const DdsCliOptions& options) {
  DdsTarget target;
  if (!options.domain_id) {
    const config::FeederConfig c = config::load_feeder_config(options.config_file);
    target.domain_id = c.dds.domain_id;
    target.profile_file = c.dds.profile_file;
    if (c.dds.ros2_naming) target.naming = dds::Naming::kRos2;
  } else {
    target.domain_id = *options.domain_id;
  }
  if (options.profile_file) target.profile_file = *options.profile_file;
  if (options.ros2_naming) target.naming = dds::Naming::kRos2;
  return target;
}

}  // namespace afsd::tools
