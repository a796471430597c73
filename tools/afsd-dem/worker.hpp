// `afsd-dem worker`: serves dem.mode remote. Announces itself on afsd/dem_worker, runs the
// DemRequests addressed to it (afsd/dem_request) one after the other from the settled bed in its
// dem cache, and publishes each result on afsd/dem_result with the request's request_id.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace afsd::dem::cli {

struct WorkerOptions {
  std::string config_path;  // the same feeder config as the daemon's (rig, dem:, powders, dds)
  std::string name;         // default: HOST-PID
  int threads = 0;          // engine threads per point; 0: dem.threads of the config
};

// Adds the subcommand and its options to `app`.
CLI::App* add_worker_command(CLI::App& app, WorkerOptions& options);

// Runs until SIGTERM or SIGINT (which cancel a point in progress). Exit 0, or throws.
int run_worker(const WorkerOptions& options);

}  // namespace afsd::dem::cli
