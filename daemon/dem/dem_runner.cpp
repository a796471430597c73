#include "daemon/dem/dem_runner.hpp"
#include "config/dem_case.hpp"

#include <spdlog/spdlog.h>

#include "models/dem/io/feeder_cache.hpp"

namespace afsd::daemon {

LocalDemRunner::LocalDemRunner(std::filesystem::path cache_dir, std::string worker_name,
                               const std::atomic<bool>& cancel)
    : cache_dir_(std::move(cache_dir)), worker_name_(std::move(worker_name)), cancel_(cancel) {}

DemRun LocalDemRunner::run(const config::FeederConfig& case_config, const dem::FeederPoint& point) {
  dem::FeederCase built = afsd::config::feeder_case_from_config(case_config);
  auto [it, inserted] = cases_.try_emplace(
      built.settled_bed_key() + " duration " + std::to_string(built.settings().duration_s), std::move(built));
  const dem::FeederCase& feeder_case = it->second;
  const std::filesystem::path bed = dem::io::settled_bed_path(feeder_case, cache_dir_);
  if (!std::filesystem::exists(bed)) {
    feeder_case.check_bed_size();  // before saying it settles one
    spdlog::info("dem: no settled bed {} yet: settling it first (minutes, once per rig and powder)", bed.string());
  }
  const dem::io::SettledEngine settled =
      dem::io::settled_feeder_engine(feeder_case, point.gap_mm, cache_dir_, &cancel_);
  if (settled.settled_now) spdlog::info("dem: bed settled in {:.1f} s: {}", settled.settle_s, settled.file.string());
  dem::FeederHooks hooks;
  hooks.cancel = &cancel_;
  DemRun out;
  out.result = feeder_case.run(*settled.engine, point, hooks);
  out.worker_name = worker_name_;
  return out;
}

dds::DemResultSample make_dem_result_sample(std::uint64_t case_id, const std::string& powder_name, const DemRun& run) {
  const dem::FeederResult& r = run.result;
  dds::DemResultSample s;
  s.case_id = case_id;
  s.request_id = run.request_id;
  s.worker_name.set(run.worker_name);
  s.powder_name.set(powder_name);
  s.u_mm_s = r.point.u_mm_s;
  s.omega_rpm = r.point.omega_rpm;
  s.gap_mm = r.point.gap_mm;
  s.mfr_g_s = r.mfr_g_s;
  s.nmfr_mm_s = r.nmfr_mm_s;
  s.phi_cell1_mean = r.phi_cell1_mean;
  s.phi_cell1_min = r.phi_cell1_min;
  s.phi_cell1_max = r.phi_cell1_max;
  s.phi_cell2_mean = r.phi_cell2_mean;
  s.phi_cell2_free_mean = r.phi_cell2_free_mean;
  s.base_force_ratio_mean = r.base_force_ratio_mean;
  s.base_force_ratio_max = r.base_force_ratio_max;
  s.base_force_n_mean = r.base_force_n_mean;
  s.screw_torque_n_m_mean = r.screw_torque_n_m_mean;
  s.loaded_particles_mean = r.loaded_particles_mean;
  s.mfr_eq12_g_s = r.mfr_eq12_g_s;
  s.jammed = r.jammed;
  s.steady = r.stopped_by == dem::StopReason::kSteady;
  s.averaged_from_s = r.averaged_from_s;
  s.averaged_to_s = r.averaged_to_s;
  s.particles = static_cast<std::uint32_t>(r.particles);
  s.steps = r.steps;
  s.wall_s = r.wall_s;
  return s;
}

}  // namespace afsd::daemon
