// dem.mode remote: operating points go as DemRequest samples to `afsd-dem worker` processes (on this
// or other hosts, same DDS domain, same config) and come back on afsd/dem_result with the request_id.
//
// Discovery: each worker publishes a DemWorker announcement with automatic liveliness
// (TopicQos::kPresence). Requests go round-robin over the workers alive; a request whose worker
// loses liveliness (killed, host gone) or leaves, or that has no answer after dem.remote_timeout_s,
// is sent to the next worker alive with the same request_id, and the first answer wins.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "daemon/dem/dem_runner.hpp"

namespace afsd::daemon {

class RemoteDemRunner final : public DemRunner {
 public:
  // `on_worker_lost` is called (on the calling thread of run()) with a sentence for the alarm.
  RemoteDemRunner(const config::FeederConfig& config, const std::atomic<bool>& cancel,
                  std::function<void(const std::string&)> on_worker_lost);
  ~RemoteDemRunner() override;
  // Waits (cancellable) for a worker when none is there yet.
  DemRun run(const config::FeederConfig& case_config, const dem::FeederPoint& point) override;

  struct Impl;  // DDS entities and listeners, shared with the listener threads

 private:
  std::unique_ptr<Impl> impl_;
  const std::atomic<bool>& cancel_;
  std::function<void(const std::string&)> on_worker_lost_;
  double timeout_s_;
  long domain_id_;
  std::uint64_t next_request_id_ = 1;
  std::size_t next_worker_ = 0;  // round-robin position
};

}  // namespace afsd::daemon
