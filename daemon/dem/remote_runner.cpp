#include "daemon/dem/remote_runner.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <vector>

#include "dds/topics.hpp"
#include "idl/demPubSubTypes.h"

namespace afsd::daemon {

namespace fdds = eprosima::fastdds::dds;

namespace {

// How often the waiting DEM thread looks at the cancel flag, the workers and the clock.
constexpr auto kPollPeriod = std::chrono::milliseconds(100);

dem::FeederResult from_idl(const msg::DemResult& in) {
  dem::FeederResult r;
  r.point = {in.u_mm_s(), in.omega_rpm(), in.gap_mm()};
  r.mfr_g_s = in.mfr_g_s();
  r.nmfr_mm_s = in.nmfr_mm_s();
  r.phi_cell1_mean = in.phi_cell1_mean();
  r.phi_cell1_min = in.phi_cell1_min();
  r.phi_cell1_max = in.phi_cell1_max();
  r.phi_cell2_mean = in.phi_cell2_mean();
  r.phi_cell2_free_mean = in.phi_cell2_free_mean();
  r.base_force_ratio_mean = in.base_force_ratio_mean();
  r.base_force_ratio_max = in.base_force_ratio_max();
  r.base_force_n_mean = in.base_force_n_mean();
  r.screw_torque_n_m_mean = in.screw_torque_n_m_mean();
  r.loaded_particles_mean = in.loaded_particles_mean();
  r.mfr_eq12_g_s = in.mfr_eq12_g_s();
  r.jammed = in.jammed();
  r.stopped_by = in.steady() ? dem::StopReason::kSteady : dem::StopReason::kDuration;
  r.averaged_from_s = in.averaged_from_s();
  r.averaged_to_s = in.averaged_to_s();
  r.measured_s = r.averaged_to_s - r.averaged_from_s;
  r.particles = in.particles();
  r.steps = in.steps();
  r.wall_s = in.wall_s();
  return r;
}

}  // namespace

// Listener callbacks run on Fast DDS threads; everything they touch is under `mutex`.
struct RemoteDemRunner::Impl : fdds::DataReaderListener {
  std::mutex mutex;
  std::condition_variable changed;
  std::map<fdds::InstanceHandle_t, std::string> worker_of_writer;
  std::set<std::string> alive;
  std::vector<std::string> lost;  // since the DEM thread last looked
  std::map<std::uint64_t, msg::DemResult> results;
  fdds::DataReader* worker_reader = nullptr;
  fdds::DataReader* result_reader = nullptr;
  fdds::DataWriter* request_writer = nullptr;
  std::unique_ptr<dds::Participant> participant;  // last member: goes first, listeners still valid
  std::string name;

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    if (reader == worker_reader) {
      msg::DemWorker w;
      while (reader->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        std::lock_guard<std::mutex> lock(mutex);
        const std::string worker = w.worker_name().to_string();
        worker_of_writer[info.publication_handle] = worker;
        if (alive.insert(worker).second) {
          spdlog::info("dem: worker '{}' on {} (pid {}, {} threads) is there", worker, w.host().to_string(), w.pid(),
                       w.threads());
        }
      }
    } else {
      msg::DemResult r;
      while (reader->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || r.request_id() == 0) continue;
        std::lock_guard<std::mutex> lock(mutex);
        results[r.request_id()] = r;
      }
    }
    changed.notify_all();
  }

  void forget(const fdds::InstanceHandle_t& writer, const char* why) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = worker_of_writer.find(writer);
    if (it == worker_of_writer.end()) return;
    if (alive.erase(it->second) > 0) lost.push_back("worker '" + it->second + "' " + why);
    changed.notify_all();
  }

  void on_liveliness_changed(fdds::DataReader* reader, const fdds::LivelinessChangedStatus& status) override {
    if (reader != worker_reader) return;
    if (status.not_alive_count_change > 0) {
      forget(status.last_publication_handle, "lost liveliness");
    } else if (status.alive_count_change > 0) {
      std::lock_guard<std::mutex> lock(mutex);
      const auto it = worker_of_writer.find(status.last_publication_handle);
      if (it != worker_of_writer.end()) alive.insert(it->second);
    }
  }

  void on_subscription_matched(fdds::DataReader* reader, const fdds::SubscriptionMatchedStatus& status) override {
    if (reader == worker_reader && status.current_count_change < 0) forget(status.last_publication_handle, "left");
  }
};

RemoteDemRunner::RemoteDemRunner(const config::FeederConfig& config, const std::atomic<bool>& cancel,
                                 std::function<void(const std::string&)> on_worker_lost)
    : impl_(std::make_unique<Impl>()),
      cancel_(cancel),
      on_worker_lost_(std::move(on_worker_lost)),
      timeout_s_(config.dem.remote_timeout_s),
      domain_id_(config.dds.domain_id) {
  Impl& d = *impl_;
  d.name = "afsd-feederd-dem-" + std::to_string(::getpid());
  d.participant = std::make_unique<dds::Participant>(config.dds.domain_id, config.dds.profile_file, d.name,
                                                     config.dds.ros2_naming ? dds::Naming::kRos2 : dds::Naming::kAfsd);
  d.request_writer =
      d.participant->make_writer<msg::DemRequestPubSubType>(dds::kDemRequestTopic, dds::TopicQos::kReply);
  d.result_reader =
      d.participant->make_reader<msg::DemResultPubSubType>(dds::kDemResultTopic, dds::TopicQos::kState, &d);
  d.worker_reader =
      d.participant->make_reader<msg::DemWorkerPubSubType>(dds::kDemWorkerTopic, dds::TopicQos::kPresence, &d);
}

RemoteDemRunner::~RemoteDemRunner() { impl_->participant.reset(); }

DemRun RemoteDemRunner::run(const config::FeederConfig& case_config, const dem::FeederPoint& point) {
  Impl& d = *impl_;
  msg::DemRequest request;
  request.request_id(next_request_id_++);
  request.requester(d.name);
  request.powder_name(case_config.powder.name);
  request.u_mm_s(point.u_mm_s);
  request.omega_rpm(point.omega_rpm);
  request.gap_mm(point.gap_mm);
  request.duration_s(case_config.dem.duration_s);

  std::string worker;  // the one working on it; empty: not sent (no worker alive)
  auto sent_at = std::chrono::steady_clock::now();
  bool waiting_logged = false;
  for (;;) {
    std::vector<std::string> lost;
    {
      std::unique_lock<std::mutex> lock(d.mutex);
      d.changed.wait_for(lock, kPollPeriod);
      if (const auto it = d.results.find(request.request_id()); it != d.results.end()) {
        DemRun out;
        out.result = from_idl(it->second);
        out.request_id = request.request_id();
        out.worker_name = it->second.worker_name().to_string();
        out.published = true;
        d.results.erase(it);
        return out;
      }
      lost.swap(d.lost);
      const bool timed_out =
          !worker.empty() && std::chrono::steady_clock::now() - sent_at > std::chrono::duration<double>(timeout_s_);
      if (timed_out) lost.push_back("worker '" + worker + "' gave no result in " + std::to_string(timeout_s_) + " s");
      const bool worker_gone = !worker.empty() && (timed_out || d.alive.count(worker) == 0);
      if ((worker.empty() || worker_gone) && !d.alive.empty()) {
        // Round-robin over the workers alive, skipping the one that just failed when there is another.
        std::vector<std::string> names(d.alive.begin(), d.alive.end());
        std::string next = names[next_worker_++ % names.size()];
        if (next == worker && names.size() > 1) next = names[next_worker_++ % names.size()];
        worker = next;
        request.worker_name(worker);
        request.time_unix_ns(dds::now_unix_ns());
        d.request_writer->write(&request);
        sent_at = std::chrono::steady_clock::now();
        spdlog::info("dem: request {} to worker '{}'", request.request_id(), worker);
      } else if (worker_gone) {
        worker.clear();  // wait for a worker to come (back)
      }
    }
    for (const std::string& why : lost) on_worker_lost_("afsd-dem " + why);
    if (cancel_.load()) {
      DemRun out;
      out.result.cancelled = true;
      return out;
    }
    if (worker.empty() && !waiting_logged) {
      spdlog::warn("dem: no afsd-dem worker on domain {} yet; request {} waits", domain_id_, request.request_id());
      waiting_logged = true;
    }
  }
}

}  // namespace afsd::daemon
