#include "daemon/dem/dem_service.hpp"
#include "config/dem_case.hpp"

#include <cxxabi.h>
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "daemon/dem/remote_runner.hpp"
#include "daemon/rt/realtime_setup.hpp"
#include "models/dem/io/feeder_cache.hpp"
#include "models/feeder/calibration.hpp"

namespace afsd::daemon {

namespace {

bool moved(const dem::FeederPoint& a, const dem::FeederPoint& b, const config::DemConfig& d, double share) {
  return std::abs(a.u_mm_s - b.u_mm_s) >= share * d.rerun_u_mm_s ||
         std::abs(a.omega_rpm - b.omega_rpm) >= share * d.rerun_omega_rpm ||
         std::abs(a.gap_mm - b.gap_mm) >= share * d.rerun_gap_mm;
}

std::string describe(const dem::FeederPoint& p) {
  char text[96];
  std::snprintf(text, sizeof text, "U %.2f mm/s, omega %.1f rpm, gap %.2f mm", p.u_mm_s, p.omega_rpm, p.gap_mm);
  return text;
}

}  // namespace

DemService::DemService(const config::FeederConfig& config, std::vector<config::MeasuredPoint> measured,
                       FeederLoop& loop, dds::DdsBridge& bridge)
    : config_(config),
      loop_(loop),
      bridge_(bridge),
      powders_(make_loop_parameters(config, 0)),
      measured_(std::move(measured)) {
  thread_ = std::thread([this] { run(); });
}

DemService::~DemService() {
  request_stop();
  if (thread_.joinable()) thread_.join();
}

void DemService::request_stop() {
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    stop_.store(true);
  }
  wake_.notify_all();
}

bool DemService::sleep_s(double seconds) {
  std::unique_lock<std::mutex> lock(wake_mutex_);
  return !wake_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return stop_.load(); });
}

void DemService::raise(dds::AlarmSeverity severity, std::uint32_t code, const char* field, const std::string& message) {
  dds::AlarmSample a;
  a.severity = severity;
  a.code = code;
  a.source.set("dem");
  a.field.set(field);
  a.message.set(message);
  if (!loop_.push_alarm(a)) spdlog::warn("dem: alarm queue full, alarm 0x{:04X} not published: {}", code, message);
}

// The thread body. Whatever ends it other than a stop request is reported: an exception by its
// message, anything else (a thread cancelled or exited from below) by the guard's destructor, which
// also runs during the forced unwinding of pthread_cancel / pthread_exit.
void DemService::run() {
  struct EndGuard {
    DemService& service;
    bool reported = false;
    ~EndGuard() {
      if (!reported) service.report_failure("the DEM thread ended unexpectedly (cancelled or exited)");
    }
  } guard{*this};
  pthread_setname_np(pthread_self(), "afsd-dem");  // for top -H and /proc/PID/task
  try {
    const std::string priority = rt::make_thread_background();
    spdlog::info("dem: thread started at {} (mode {})", priority,
                 config_.dem.mode == config::DemMode::kRemote ? "remote" : "thread");
    if (config_.dem.mode == config::DemMode::kRemote) {
      runner_ = std::make_unique<RemoteDemRunner>(config_, stop_, [this](const std::string& why) {
        spdlog::warn("dem: {}", why);
        raise(dds::AlarmSeverity::kWarning, alarm_code::kDemWorkerLost, "", why);
      });
    } else {
      runner_ = std::make_unique<LocalDemRunner>(afsd::config::default_cache_dir(config_.dem), "afsd-feederd", stop_);
    }
    if (!measured_.empty()) {
      spdlog::info("dem: {} measured points from {}", measured_.size(), config_.dem.measured_points_file);
      calibrate(config_.powder.name);
    }
    follow_loop();
    guard.reported = true;
  } catch (const abi::__forced_unwind&) {
    throw;  // pthread_cancel / pthread_exit: must propagate; the guard reports it
  } catch (const dem::Cancelled&) {
    guard.reported = true;  // stopping during a settle
  } catch (const std::exception& e) {
    guard.reported = true;
    report_failure(e.what());
  } catch (...) {
    guard.reported = true;
    report_failure("an exception that is not a std::exception");
  }
}

void DemService::report_failure(const std::string& why) {
  if (stop_.load()) return;  // stopping: a cancelled point is no failure
  spdlog::error("dem: {}; the DEM thread stops, the daemon runs on the model alone", why);
  raise(dds::AlarmSeverity::kError, alarm_code::kDemFailed, "", "DEM stopped, on the model alone: " + why);
}

void DemService::follow_loop() {
  while (sleep_s(kPollS)) {
    const LoopStatus status = loop_.status();
    if (!point_due(status, std::chrono::steady_clock::now())) continue;
    const std::string powder = candidate_powder_;
    if (refused_powders_.contains(powder)) continue;
    const dem::FeederPoint point = candidate_;
    // The loop's model at the same instant: its jam verdict is what the DEM's is checked against.
    const bool model_jam = status.rf > status.rf_crit;
    const config::FeederConfig case_config = config::with_powder(config_, powder);
    spdlog::info("dem: running {} (powder {}, {} s simulated)", describe(point), powder, config_.dem.duration_s);
    DemRun run;
    try {
      run = run_counted(case_config, point);
    } catch (const dem::BedTooLarge& e) {
      // A powder too fine for the case at its real size: none of its points can run, the others' can.
      refused_powders_.insert(powder);
      spdlog::warn("dem: no DEM for powder {}: {}; the loop runs on the model for it", powder, e.what());
      raise(dds::AlarmSeverity::kWarning, alarm_code::kDemPowderRefused, "max_bed_particles",
            "no DEM for powder " + powder + ": " + e.what());
      continue;
    }
    if (run.result.cancelled) return;
    have_last_run_ = true;
    last_run_ = point;
    last_run_powder_ = powder;
    handle(powder, run, model_jam, status);
  }
}

DemRun DemService::run_counted(const config::FeederConfig& case_config, const dem::FeederPoint& point) {
  struct Running {  // idle again however the run ends, a throw included
    std::atomic<bool>& flag;
    ~Running() { flag = false; }
  } running{running_};
  ++points_begun_;
  running_ = true;
  return runner_->run(case_config, point);
}

// True when the loop has held one operating point for kSteadyS and it differs from the last point
// run by at least one rerun threshold (or the powder changed). A stopped screw is no point.
bool DemService::point_due(const LoopStatus& status, std::chrono::steady_clock::time_point now) {
  const bool feeding = status.lifecycle == Lifecycle::kRunning && status.omega_rpm > config_.jam.stopped_omega_rpm;
  if (!feeding) {
    have_candidate_ = false;
    return false;
  }
  const dem::FeederPoint p{std::max(0.0, status.u_mm_s), status.omega_rpm, status.gap_mm};
  const std::string powder(status.powder_name.view());
  if (!have_candidate_ || powder != candidate_powder_ || moved(p, candidate_, config_.dem, 0.5)) {
    have_candidate_ = true;
    candidate_ = p;
    candidate_powder_ = powder;
    candidate_since_ = now;
    return false;
  }
  if (now - candidate_since_ < std::chrono::duration<double>(kSteadyS)) return false;
  return !have_last_run_ || powder != last_run_powder_ || moved(candidate_, last_run_, config_.dem, 1.0);
}

void DemService::handle(const std::string& powder, const DemRun& run, bool model_jam_predicted,
                        const LoopStatus& status) {
  const dem::FeederResult& r = run.result;
  const std::uint64_t case_id = next_case_id_++;
  spdlog::info("dem: case {} by {}: {}: MFR {:.4f} g/s, phi_I {:.3f}, {} ({} particles, {} steps, {:.1f} s wall)",
               case_id, run.worker_name, describe(r.point), r.mfr_g_s, r.phi_cell1_mean, r.jammed ? "jammed" : "free",
               r.particles, r.steps, r.wall_s);
  if (!run.published && !bridge_.push_dem_result(make_dem_result_sample(case_id, powder, run))) {
    spdlog::warn("dem: case {} not published: DEM result queue full", case_id);
  }
  if (table_.size() == kMaxTableEntries) table_.erase(table_.begin());
  table_.push_back({powder, r, model_jam_predicted});

  if (r.jammed != model_jam_predicted) {
    dds::FixedText<192> text;
    text.format("DEM case %llu at %s: DEM %s (phi_I %.3f vs phi_j %.2f), model %s (RF %.2f vs RF_crit %.2f)",
                static_cast<unsigned long long>(case_id), describe(r.point).c_str(), r.jammed ? "jammed" : "free",
                r.phi_cell1_mean, config_.dem.phi_jam, model_jam_predicted ? "jammed" : "free", status.rf,
                status.rf_crit);
    raise(dds::AlarmSeverity::kWarning, alarm_code::kDemJamDisagrees, "jammed", text.data);
  }
  calibrate(powder);
}

// Refits the powder's coefficients from its table entries and (for the config's powder) the
// measured points; logs what the calibration made of them, and hands a changed set to the loop under
// a new version with where each coefficient comes from.
void DemService::calibrate(const std::string& powder) {
  const std::size_t index = powders_.find_powder(powder);
  if (index >= powders_.powder_count) return;
  PowderEntry& entry = powders_.powders[index];
  const feeder::FeederModel model(powders_.geometry, entry.physics, entry.mfr);

  std::vector<feeder::CalibrationPoint> points;
  for (const DemTableEntry& e : table_) {
    if (e.powder_name != powder) continue;
    const feeder::OperatingPoint op{e.result.point.u_mm_s, e.result.point.omega_rpm, e.result.point.gap_mm};
    points.push_back({op, e.result.mfr_g_s, e.result.jammed});
  }
  const std::size_t dem_points = points.size();
  if (powder == config_.powder.name) points.insert(points.end(), measured_.begin(), measured_.end());

  const feeder::Calibration calibration =
      feeder::calibrate(model, points, {config_.dem.calibration_min_points_per_branch});
  const feeder::MfrFit& fit = calibration.mfr;
  ModelCalibration& state = calibrated_[index];
  const double rf_crit_dem = calibration.rf_crit.value_or(feeder::kNotAvailable);
  const bool rf_crit_changed = std::isnan(rf_crit_dem) != std::isnan(state.rf_crit_dem) ||
                               (!std::isnan(rf_crit_dem) && rf_crit_dem != state.rf_crit_dem);
  const bool changed = fit.coefficients.phi_gap != entry.mfr.phi_gap ||
                       fit.coefficients.phi_screw_eta != entry.mfr.phi_screw_eta || rf_crit_changed;
  const std::string report = feeder::describe(calibration);
  if (!changed) {
    spdlog::info("dem: calibration for powder {} from {} DEM and {} measured points: {}; nothing changed", powder,
                 dem_points, points.size() - dem_points, report);
    return;
  }
  // A coefficient kept keeps its source (the powder file, or the earlier fit that set it).
  auto take = [](CoefficientSource& source, const feeder::CoefficientFit& c) {
    if (c.fitted()) source = {true, static_cast<std::uint32_t>(c.branch_points), c.std_error};
  };
  take(state.phi_gap, fit.phi_gap);
  take(state.phi_screw_eta, fit.phi_screw_eta);
  state.rf_crit_dem = rf_crit_dem;
  entry.mfr = fit.coefficients;
  state.version = ++calibration_version_;
  state.powder_name.set(powder);
  state.mfr = entry.mfr;
  loop_.calibration_input().publish(state);
  spdlog::info("dem: calibration {} for powder {} from {} DEM and {} measured points (rms {:.3g} g/s): {}",
               state.version, powder, dem_points, points.size() - dem_points, fit.rms_residual_g_s, report);
  auto brief = [](const feeder::CoefficientFit& c) {
    return c.fitted() ? "fitted, " + std::to_string(c.branch_points) + " points" : std::string("kept");
  };
  dds::FixedText<24> rf_crit_text;
  rf_crit_text.set("none");
  if (calibration.rf_crit) rf_crit_text.format("%.3g", *calibration.rf_crit);
  dds::FixedText<192> text;
  text.format("calibration %u for powder %s: phi_gap %.4g (%s), phi_screw_eta %.4g (%s), RF_crit(DEM) %s",
              state.version, powder.c_str(), state.mfr.phi_gap, brief(fit.phi_gap).c_str(), state.mfr.phi_screw_eta,
              brief(fit.phi_screw_eta).c_str(), rf_crit_text.data);
  raise(dds::AlarmSeverity::kInfo, alarm_code::kDemCalibrated, "", text.data);
}

}  // namespace afsd::daemon
