#include "daemon/telemetry.hpp"

namespace afsd::daemon {

namespace {

dds::Cia402State wire_state(ds402::State s) noexcept {
  switch (s) {
    case ds402::State::kNotReadyToSwitchOn: return dds::Cia402State::kNotReadyToSwitchOn;
    case ds402::State::kSwitchOnDisabled: return dds::Cia402State::kSwitchOnDisabled;
    case ds402::State::kReadyToSwitchOn: return dds::Cia402State::kReadyToSwitchOn;
    case ds402::State::kSwitchedOn: return dds::Cia402State::kSwitchedOn;
    case ds402::State::kOperationEnabled: return dds::Cia402State::kOperationEnabled;
    case ds402::State::kQuickStopActive: return dds::Cia402State::kQuickStopActive;
    case ds402::State::kFaultReactionActive: return dds::Cia402State::kFaultReactionActive;
    case ds402::State::kFault: return dds::Cia402State::kFault;
    case ds402::State::kUnknown: return dds::Cia402State::kUnknown;
  }
  return dds::Cia402State::kUnknown;
}

}  // namespace

dds::BusState wire_bus_state(can::BusState s, bool simulated) noexcept {
  if (simulated && s == can::BusState::kErrorActive) return dds::BusState::kSimulated;
  switch (s) {
    case can::BusState::kErrorActive: return dds::BusState::kErrorActive;
    case can::BusState::kErrorWarning: return dds::BusState::kErrorWarning;
    case can::BusState::kErrorPassive: return dds::BusState::kErrorPassive;
    case can::BusState::kBusOff: return dds::BusState::kBusOff;
    case can::BusState::kDown: return dds::BusState::kBusOff;
  }
  return dds::BusState::kUnknown;
}

dds::DriveStateSample drive_state_sample(const LoopDrive& drive, double velocity_target_rpm) noexcept {
  dds::DriveStateSample d;
  d.node_id = drive.node_id();
  d.role = drive.role();
  d.cia402_state = wire_state(drive.state());
  d.statusword = drive.feedback().statusword;
  d.velocity_rpm = drive.actual_output_rpm();
  d.velocity_target_rpm = velocity_target_rpm;
  d.torque_percent = drive.actual_torque_percent();
  d.error_code = drive.feedback().error_code;
  const asda_a2::Alarm* alarm = drive.alarm();
  d.alarm_name.set(alarm != nullptr ? alarm->id : "");
  d.heartbeat_ok = drive.heartbeat_ok();
  return d;
}

dds::SetpointSample setpoint_sample(std::uint64_t cycle, dds::Lifecycle lifecycle, const OperatorSettings& settings,
                                    const control::Setpoint& setpoint, const control::PlantState& plant) noexcept {
  dds::SetpointSample s;
  s.cycle = cycle;
  s.lifecycle = lifecycle;
  s.enabled = settings.request.enabled;
  s.target_mode = settings.request.mfr_mode ? dds::TargetMode::kMfr : dds::TargetMode::kOmega;
  s.omega_asked_rpm = setpoint.omega_asked_rpm;
  s.omega_cmd_rpm = setpoint.omega_cmd_rpm;
  s.omega_measured_rpm = plant.omega_rpm;
  s.omega_limit_rpm = setpoint.omega_limit_rpm;
  s.u_asked_mm_s = setpoint.u_asked_mm_s;
  s.u_cmd_mm_s = setpoint.u_cmd_mm_s;
  s.u_measured_mm_s = plant.u_mm_s;
  s.mfr_target_g_s = settings.request.mfr_mode ? settings.request.mfr_g_s : 0.0;
  s.gap_mm = settings.gap_mm;
  s.clamp_reason = setpoint.clamp_reason;
  return s;
}

dds::PredictionSample prediction_sample(const control::PlantState& plant, const OperatorSettings& settings,
                                        const LoopParameters& parameters, const feeder::Evaluation& prediction,
                                        std::uint32_t model_version, const ModelCalibration& calibration,
                                        const DepositedPowder& powder) noexcept {
  dds::PredictionSample p;
  p.u_basis_mm_s = plant.u_mm_s;
  p.omega_basis_rpm = plant.omega_rpm;
  p.gap_mm = settings.gap_mm;
  p.powder_name = parameters.powder().name;
  p.rf = prediction.rf;  // +inf when the gap takes nothing away
  p.rf_crit = prediction.rf_crit;
  p.omega_jam_rpm = prediction.omega_jam_rpm;
  p.omega_knee_rpm = prediction.omega_knee_rpm;
  p.mfr_g_s = prediction.mfr_g_s;
  p.nmfr_mm_s = prediction.nmfr_mm_s;
  p.margin = prediction.margin;
  p.jam_predicted = prediction.jammed && plant.omega_rpm > parameters.limits.stopped_omega_rpm;
  p.model_version = model_version;
  p.phi_gap = parameters.powder().mfr.phi_gap;
  p.phi_screw_eta = parameters.powder().mfr.phi_screw_eta;
  if (calibration.version != 0 && calibration.powder_name.view() == parameters.powder().name.view()) {
    p.phi_gap_fitted = calibration.phi_gap.fitted;
    p.phi_gap_points = calibration.phi_gap.branch_points;
    p.phi_gap_std_error = calibration.phi_gap.std_error;
    p.phi_screw_eta_fitted = calibration.phi_screw_eta.fitted;
    p.phi_screw_eta_points = calibration.phi_screw_eta.branch_points;
    p.phi_screw_eta_std_error = calibration.phi_screw_eta.std_error;
    p.rf_crit_dem = calibration.rf_crit_dem;
  }
  p.deposited_g = powder.deposited_g;
  p.travel_mm = powder.travel_mm;
  p.deposited_g_per_mm = powder.travel_mm > 0.0 ? powder.deposited_g / powder.travel_mm : 0.0;
  return p;
}

dds::LoopHealthSample health_sample(const LoopTiming& timing, dds::BusState bus_state, const BusJunk& junk) noexcept {
  dds::LoopHealthSample h;
  h.period_us = static_cast<double>(timing.period_ns) / 1000.0;
  const rt::LatencySummary wake = timing.wake_latency.summary();
  h.wake_latency_min_us = wake.min_us;
  h.wake_latency_mean_us = wake.mean_us;
  h.wake_latency_p99_us = wake.p99_us;
  h.wake_latency_max_us = wake.max_us;
  const rt::LatencySummary r = timing.read_time.summary();
  const rt::LatencySummary u = timing.update_time.summary();
  const rt::LatencySummary w = timing.write_time.summary();
  h.read_mean_us = r.mean_us;
  h.read_max_us = r.max_us;
  h.update_mean_us = u.mean_us;
  h.update_max_us = u.max_us;
  h.write_mean_us = w.mean_us;
  h.write_max_us = w.max_us;
  h.overruns = timing.overruns;
  h.cycles = timing.cycles;
  h.bus_state = bus_state;
  h.sched_policy.set(timing.fifo ? "SCHED_FIFO" : "SCHED_OTHER");
  h.sched_priority = timing.fifo ? timing.rt_priority : 0;
  h.memory_locked = timing.memory_locked;
  h.pdo_length_errors = junk.pdo_length_errors;
  h.implausible_samples = junk.implausible_samples;
  h.emcy_junk = junk.emcy_junk;
  return h;
}

}  // namespace afsd::daemon
