// Who runs a DEM operating point for the daemon's DEM thread: the thread itself (dem.mode thread,
// LocalDemRunner) or afsd-dem worker processes over DDS (dem.mode remote, RemoteDemRunner in
// remote_runner.hpp). Also used by `afsd-dem worker`, which runs requests with a LocalDemRunner.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "config/feeder_config.hpp"
#include "dds/samples.hpp"
#include "models/dem/feeder_case.hpp"

namespace afsd::daemon {

struct DemRun {
  dem::FeederResult result;
  std::uint64_t request_id = 0;  // remote: the DemRequest answered
  std::string worker_name;       // who ran it
  bool published = false;        // already on afsd/dem_result (a worker publishes its own results)
};

class DemRunner {
 public:
  virtual ~DemRunner() = default;
  // Runs `point` of the feeder case that `case_config` describes (rig:, dem: and its powder). Throws
  // on failure with a message naming the cause; returns early with result.cancelled when the cancel
  // flag it was built with is set.
  virtual DemRun run(const config::FeederConfig& case_config, const dem::FeederPoint& point) = 0;
};

// Runs points in the calling thread with run_feeder_point, from settled beds cached in cache_dir
// (settled there on first use).
class LocalDemRunner final : public DemRunner {
 public:
  LocalDemRunner(std::filesystem::path cache_dir, std::string worker_name, const std::atomic<bool>& cancel);
  DemRun run(const config::FeederConfig& case_config, const dem::FeederPoint& point) override;

 private:
  std::filesystem::path cache_dir_;
  std::string worker_name_;
  const std::atomic<bool>& cancel_;
  std::map<std::string, dem::FeederCase> cases_;  // by settled-bed key: the geometry is built once
};

// The wire sample of a result.
dds::DemResultSample make_dem_result_sample(std::uint64_t case_id, const std::string& powder_name, const DemRun& run);

}  // namespace afsd::daemon
