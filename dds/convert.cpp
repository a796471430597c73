#include "dds/convert.hpp"

#include <limits>

namespace afsd::dds {

namespace {

// The plain enums are the IDL enums by value; a reordering in either breaks the build here.
static_assert(static_cast<int>(ClampReason::kUnreachable) == msg::CLAMP_UNREACHABLE);
static_assert(static_cast<int>(Cia402State::kFault) == msg::CIA402_FAULT);
static_assert(static_cast<int>(DriveRole::kTraverse) == msg::DRIVE_TRAVERSE);
static_assert(static_cast<int>(AlarmSeverity::kCritical) == msg::SEVERITY_CRITICAL);
static_assert(static_cast<int>(BusState::kSimulated) == msg::BUS_SIMULATED);
static_assert(static_cast<int>(TargetMode::kMfr) == msg::TARGET_MFR);
static_assert(static_cast<int>(CommandKind::kNmtReset) == msg::COMMAND_NMT_RESET);
static_assert(static_cast<int>(SdoType::kI32) == msg::SDO_I32);

template <typename IdlEnum, typename PlainEnum>
IdlEnum idl(PlainEnum v) {
  return static_cast<IdlEnum>(static_cast<std::uint32_t>(v));
}

// Out-of-range values stay out of range (saturated) so that is_known() can reject them.
template <typename PlainEnum, typename IdlEnum>
PlainEnum plain(IdlEnum v) noexcept {
  const auto raw = static_cast<std::uint32_t>(v);
  return static_cast<PlainEnum>(raw > std::numeric_limits<std::uint8_t>::max() ? 255U : raw);
}

}  // namespace

void to_idl(const DriveStateSample& in, msg::DriveState& out) {
  out.node_id(in.node_id);
  out.role(idl<msg::DriveRole>(in.role));
  out.cia402_state(idl<msg::Cia402State>(in.cia402_state));
  out.statusword(in.statusword);
  out.velocity_rpm(in.velocity_rpm);
  out.velocity_target_rpm(in.velocity_target_rpm);
  out.torque_percent(in.torque_percent);
  out.error_code(in.error_code);
  out.alarm_name() = in.alarm_name.data;
  out.heartbeat_ok(in.heartbeat_ok);
  out.time_unix_ns(in.time_unix_ns);
}

void to_idl(const DriveIdentitySample& in, msg::DriveIdentity& out) {
  out.node_id(in.node_id);
  out.role(idl<msg::DriveRole>(in.role));
  out.vendor_id(in.vendor_id);
  out.product_code(in.product_code);
  out.revision(in.revision);
  out.serial_number(in.serial_number);
  out.device_name() = in.device_name.data;
  out.time_unix_ns(in.time_unix_ns);
}

void to_idl(const SetpointSample& in, msg::FeederSetpoint& out) {
  out.cycle(in.cycle);
  out.enabled(in.enabled);
  out.lifecycle(idl<msg::Lifecycle>(in.lifecycle));
  out.target_mode(idl<msg::TargetMode>(in.target_mode));
  out.omega_asked_rpm(in.omega_asked_rpm);
  out.omega_cmd_rpm(in.omega_cmd_rpm);
  out.omega_measured_rpm(in.omega_measured_rpm);
  out.omega_limit_rpm(in.omega_limit_rpm);
  out.u_asked_mm_s(in.u_asked_mm_s);
  out.u_cmd_mm_s(in.u_cmd_mm_s);
  out.u_measured_mm_s(in.u_measured_mm_s);
  out.mfr_target_g_s(in.mfr_target_g_s);
  out.gap_mm(in.gap_mm);
  out.clamp_reason(idl<msg::ClampReason>(in.clamp_reason));
  out.time_unix_ns(in.time_unix_ns);
}

void to_idl(const PredictionSample& in, msg::FeederPrediction& out) {
  out.u_basis_mm_s(in.u_basis_mm_s);
  out.omega_basis_rpm(in.omega_basis_rpm);
  out.gap_mm(in.gap_mm);
  out.powder_name() = in.powder_name.data;
  out.rf(in.rf);
  out.rf_crit(in.rf_crit);
  out.omega_jam_rpm(in.omega_jam_rpm);
  out.omega_knee_rpm(in.omega_knee_rpm);
  out.mfr_g_s(in.mfr_g_s);
  out.nmfr_mm_s(in.nmfr_mm_s);
  out.margin(in.margin);
  out.jam_predicted(in.jam_predicted);
  out.model_version(in.model_version);
  out.phi_gap(in.phi_gap);
  out.phi_screw_eta(in.phi_screw_eta);
  out.phi_gap_fitted(in.phi_gap_fitted);
  out.phi_gap_points(in.phi_gap_points);
  out.phi_gap_std_error(in.phi_gap_std_error);
  out.phi_screw_eta_fitted(in.phi_screw_eta_fitted);
  out.phi_screw_eta_points(in.phi_screw_eta_points);
  out.phi_screw_eta_std_error(in.phi_screw_eta_std_error);
  out.rf_crit_dem(in.rf_crit_dem);
  out.deposited_g_per_mm(in.deposited_g_per_mm);
  out.deposited_g(in.deposited_g);
  out.travel_mm(in.travel_mm);
  out.time_unix_ns(in.time_unix_ns);
}

void to_idl(const DemResultSample& in, msg::DemResult& out) {
  out.case_id(in.case_id);
  out.request_id(in.request_id);
  out.worker_name() = in.worker_name.data;
  out.powder_name() = in.powder_name.data;
  out.u_mm_s(in.u_mm_s);
  out.omega_rpm(in.omega_rpm);
  out.gap_mm(in.gap_mm);
  out.mfr_g_s(in.mfr_g_s);
  out.nmfr_mm_s(in.nmfr_mm_s);
  out.phi_cell1_mean(in.phi_cell1_mean);
  out.phi_cell1_min(in.phi_cell1_min);
  out.phi_cell1_max(in.phi_cell1_max);
  out.phi_cell2_mean(in.phi_cell2_mean);
  out.phi_cell2_free_mean(in.phi_cell2_free_mean);
  out.base_force_ratio_mean(in.base_force_ratio_mean);
  out.base_force_ratio_max(in.base_force_ratio_max);
  out.base_force_n_mean(in.base_force_n_mean);
  out.screw_torque_n_m_mean(in.screw_torque_n_m_mean);
  out.loaded_particles_mean(in.loaded_particles_mean);
  out.mfr_eq12_g_s(in.mfr_eq12_g_s);
  out.jammed(in.jammed);
  out.steady(in.steady);
  out.averaged_from_s(in.averaged_from_s);
  out.averaged_to_s(in.averaged_to_s);
  out.particles(in.particles);
  out.steps(in.steps);
  out.wall_s(in.wall_s);
  out.time_unix_ns(in.time_unix_ns);
}

void to_idl(const AlarmSample& in, msg::Alarm& out) {
  out.alarm_id(in.alarm_id);
  out.severity(idl<msg::AlarmSeverity>(in.severity));
  out.code(in.code);
  out.source() = in.source.data;
  out.field() = in.field.data;
  out.message() = in.message.data;
  out.active(in.active);
  out.time_unix_ns(in.time_unix_ns);
}

void to_idl(const LoopHealthSample& in, std::uint64_t dds_dropped_samples, msg::LoopHealth& out) {
  out.period_us(in.period_us);
  out.wake_latency_min_us(in.wake_latency_min_us);
  out.wake_latency_mean_us(in.wake_latency_mean_us);
  out.wake_latency_p99_us(in.wake_latency_p99_us);
  out.wake_latency_max_us(in.wake_latency_max_us);
  out.read_mean_us(in.read_mean_us);
  out.read_max_us(in.read_max_us);
  out.update_mean_us(in.update_mean_us);
  out.update_max_us(in.update_max_us);
  out.write_mean_us(in.write_mean_us);
  out.write_max_us(in.write_max_us);
  out.overruns(in.overruns);
  out.cycles(in.cycles);
  out.bus_state(idl<msg::BusState>(in.bus_state));
  out.error_counters_known(in.error_counters_known);
  out.tx_error_count(in.tx_error_count);
  out.rx_error_count(in.rx_error_count);
  out.bus_off_restarts(in.bus_off_restarts);
  out.sched_policy() = in.sched_policy.data;
  out.sched_priority(in.sched_priority);
  out.memory_locked(in.memory_locked);
  out.pdo_length_errors(in.pdo_length_errors);
  out.implausible_samples(in.implausible_samples);
  out.emcy_junk(in.emcy_junk);
  out.dds_dropped_samples(dds_dropped_samples);
  out.time_unix_ns(in.time_unix_ns);
}

void to_idl(const ConfigurationSample& in, msg::FeederConfiguration& out) {
  out.config_file() = in.config_file.data;
  out.powder_name() = in.powder_name.data;
  out.powder_density_kg_m3(in.powder_density_kg_m3);
  out.powder_d50_mm(in.powder_d50_mm);
  out.rf_crit(in.rf_crit);
  out.funnel_inner_diameter_mm(in.funnel_inner_diameter_mm);
  out.blade_diameter_mm(in.blade_diameter_mm);
  out.shaft_diameter_mm(in.shaft_diameter_mm);
  out.pitch_mm(in.pitch_mm);
  out.blade_thickness_mm(in.blade_thickness_mm);
  out.gap_mm(in.gap_mm);
  out.jam_margin_fraction(in.jam_margin_fraction);
  out.omega_max_rpm(in.omega_max_rpm);
  out.u_max_mm_s(in.u_max_mm_s);
  out.omega_ramp_rpm_s(in.omega_ramp_rpm_s);
  out.loop_rate_hz(in.loop_rate_hz);
  out.telemetry_rate_hz(in.telemetry_rate_hz);
  out.can_interface() = in.can_interface.data;
  out.screw_node_id(in.screw_node_id);
  out.traverse_node_id(in.traverse_node_id);
  out.time_unix_ns(in.time_unix_ns);
}

void to_idl(const CommandReplySample& in, msg::CommandReply& out) {
  out.command_id(in.command_id);
  out.sender() = in.sender.data;
  out.accepted(in.accepted);
  out.field() = in.field.data;
  out.reason() = in.reason.data;
  out.sdo_abort_code(in.sdo_abort_code);
  out.sdo_raw(in.sdo_raw);
  out.sdo_value(in.sdo_value);
  out.sdo_size(in.sdo_size);
  out.sdo_text() = in.sdo_text.data;
  out.time_unix_ns(in.time_unix_ns);
}

CommandSample from_idl(const msg::FeederCommand& in) noexcept {
  CommandSample out;
  out.command_id = in.command_id();
  out.sender.set(in.sender().c_str());
  out.kind = plain<CommandKind>(in.kind());
  out.target_mode = plain<TargetMode>(in.target_mode());
  out.omega_target_rpm = in.omega_target_rpm();
  out.mfr_target_g_s = in.mfr_target_g_s();
  out.u_target_given = in.u_target_given();
  out.u_target_mm_s = in.u_target_mm_s();
  out.gap_mm = in.gap_mm();
  out.powder_name.set(in.powder_name().c_str());
  out.alarm_code = in.alarm_code();
  out.node_id = in.node_id();
  out.sdo_index = in.sdo_index();
  out.sdo_sub = in.sdo_sub();
  out.sdo_type = plain<SdoType>(in.sdo_type());
  out.sdo_value = in.sdo_value();
  out.time_unix_ns = in.time_unix_ns();
  return out;
}

}  // namespace afsd::dds
