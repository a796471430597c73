#include "tools/afsd-dem/worker.hpp"
#include "config/dem_case.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>

#include "config/feeder_config.hpp"
#include "daemon/dem/dem_runner.hpp"
#include "daemon/rt/realtime_setup.hpp"
#include "dds/convert.hpp"
#include "dds/topics.hpp"
#include "idl/demPubSubTypes.h"
#include "models/dem/io/feeder_cache.hpp"

namespace afsd::dem::cli {

namespace {

namespace fdds = eprosima::fastdds::dds;

// Requests addressed to this worker, from Fast DDS's listener thread to the worker's main thread.
class RequestQueue : public fdds::DataReaderListener {
 public:
  RequestQueue(std::string name, std::uint64_t start_unix_ns) : name_(std::move(name)), start_unix_ns_(start_unix_ns) {}

  void on_data_available(fdds::DataReader* reader) override {
    msg::DemRequest r;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
      // The request topic keeps a history for late readers: what was sent before this worker
      // started was meant for another run of it.
      if (!info.valid_data || r.worker_name().to_string() != name_ || r.time_unix_ns() < start_unix_ns_) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(r);
      ready_.notify_all();
    }
  }

  // Waits for a request or the stop flag; false when stopping.
  bool pop(msg::DemRequest& out, const std::atomic<bool>& stop) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (queue_.empty()) {
      if (stop.load()) return false;
      ready_.wait_for(lock, std::chrono::milliseconds(100));
    }
    out = queue_.front();
    queue_.pop_front();
    return !stop.load();
  }

 private:
  std::string name_;
  std::uint64_t start_unix_ns_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<msg::DemRequest> queue_;
};

std::string host_name() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return host;
}

}  // namespace

CLI::App* add_worker_command(CLI::App& app, WorkerOptions& options) {
  CLI::App* worker = app.add_subcommand("worker", "serve dem.mode remote: run the daemon's DEM requests over DDS");
  worker->add_option("--config", options.config_path, "feeder config YAML (the daemon's)")->required();
  worker->add_option("--name", options.name, "worker name the daemon addresses (default HOST-PID)");
  worker->add_option("--threads", options.threads, "engine threads per point (default dem.threads)")
      ->check(CLI::Range(1, 256));
  return worker;
}

int run_worker(const WorkerOptions& options) {
  config::FeederConfig config = config::load_feeder_config(options.config_path);
  if (options.threads > 0) config.dem.threads = options.threads;
  const std::string name = options.name.empty() ? host_name() + "-" + std::to_string(::getpid()) : options.name;

  // SIGTERM / SIGINT go to a thread of their own, which cancels the point in progress.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::atomic<bool> stop{false};
  std::thread signal_thread([&] {
    int signal = 0;
    sigwait(&signals, &signal);
    stop.store(true);
  });

  RequestQueue requests(name, dds::now_unix_ns());
  dds::Participant participant(config.dds.domain_id, config.dds.profile_file, "afsd-dem-worker-" + name,
                               config.dds.ros2_naming ? dds::Naming::kRos2 : dds::Naming::kAfsd);
  fdds::DataWriter* result_writer =
      participant.make_writer<msg::DemResultPubSubType>(dds::kDemResultTopic, dds::TopicQos::kState);
  fdds::DataWriter* presence_writer =
      participant.make_writer<msg::DemWorkerPubSubType>(dds::kDemWorkerTopic, dds::TopicQos::kPresence);
  participant.make_reader<msg::DemRequestPubSubType>(dds::kDemRequestTopic, dds::TopicQos::kReply, &requests);
  // Background work even on a host of its own; the engine threads started below inherit it.
  const std::string priority = rt::make_thread_background();
  msg::DemWorker presence;
  presence.worker_name(name);
  presence.host(host_name());
  presence.pid(::getpid());
  presence.threads(config.dem.threads);
  presence.time_unix_ns(dds::now_unix_ns());
  presence_writer->write(&presence);
  std::fprintf(stderr, "afsd-dem worker %s: on domain %ld at %s, cache %s\n", name.c_str(), config.dds.domain_id,
               priority.c_str(), afsd::config::default_cache_dir(config.dem).c_str());

  daemon::LocalDemRunner runner(afsd::config::default_cache_dir(config.dem), name, stop);
  std::uint64_t case_id = 0;
  msg::DemRequest r;
  while (requests.pop(r, stop)) {
    std::fprintf(stderr, "afsd-dem worker %s: request %llu from %s: running U %.2f mm/s, omega %.1f rpm, gap %.2f mm\n",
                 name.c_str(), static_cast<unsigned long long>(r.request_id()), r.requester().c_str(), r.u_mm_s(),
                 r.omega_rpm(), r.gap_mm());
    try {
      config::FeederConfig case_config = config::with_powder(config, r.powder_name().to_string());
      case_config.dem.duration_s = r.duration_s();
      daemon::DemRun run = runner.run(case_config, {r.u_mm_s(), r.omega_rpm(), r.gap_mm()});
      if (run.result.cancelled) break;
      run.request_id = r.request_id();
      dds::DemResultSample sample = daemon::make_dem_result_sample(++case_id, case_config.powder.name, run);
      sample.time_unix_ns = dds::now_unix_ns();
      msg::DemResult out;
      dds::to_idl(sample, out);
      result_writer->write(&out);
      std::fprintf(stderr, "afsd-dem worker %s: request %llu done: MFR %.4f g/s, %s, %.1f s wall\n", name.c_str(),
                   static_cast<unsigned long long>(r.request_id()), run.result.mfr_g_s,
                   run.result.jammed ? "jammed" : "free", run.result.wall_s);
    } catch (const std::exception& e) {
      // The daemon re-sends to another worker after dem.remote_timeout_s; this worker stays up.
      std::fprintf(stderr, "afsd-dem worker %s: request %llu failed: %s\n", name.c_str(),
                   static_cast<unsigned long long>(r.request_id()), e.what());
    }
  }
  // Wake the signal thread if the loop ended for another reason than a signal.
  if (!stop.load()) ::kill(::getpid(), SIGTERM);
  signal_thread.join();
  std::fprintf(stderr, "afsd-dem worker %s: stopped after %llu results\n", name.c_str(),
               static_cast<unsigned long long>(case_id));
  return 0;
}

}  // namespace afsd::dem::cli
