#include "tools/monitor_json.hpp"

#include "dds/samples.hpp"

namespace afsd::tools {

namespace {

template <typename PlainEnum, typename IdlEnum>
const char* enum_name(IdlEnum v) {
  const auto raw = static_cast<std::uint32_t>(v);
  return raw > 255U ? "unknown" : dds::to_string(static_cast<PlainEnum>(raw));
}

}  // namespace

// The key is the accessor's own name, so JSON keys cannot drift from the IDL field names.
#define AFSD_NUM(name) j[#name] = s.name()
#define AFSD_STR(name) j[#name] = s.name().to_string()
#define AFSD_ENUM(name, PlainEnum) j[#name] = enum_name<dds::PlainEnum>(s.name())

nlohmann::json to_json(const msg::DriveState& s) {
  nlohmann::json j;
  AFSD_NUM(node_id);
  AFSD_ENUM(role, DriveRole);
  AFSD_ENUM(cia402_state, Cia402State);
  AFSD_NUM(statusword);
  AFSD_NUM(velocity_rpm);
  AFSD_NUM(velocity_target_rpm);
  AFSD_NUM(torque_percent);
  AFSD_NUM(error_code);
  AFSD_STR(alarm_name);
  AFSD_NUM(heartbeat_ok);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::DriveIdentity& s) {
  nlohmann::json j;
  AFSD_NUM(node_id);
  AFSD_ENUM(role, DriveRole);
  AFSD_NUM(vendor_id);
  AFSD_NUM(product_code);
  AFSD_NUM(revision);
  AFSD_NUM(serial_number);
  AFSD_STR(device_name);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::FeederSetpoint& s) {
  nlohmann::json j;
  AFSD_NUM(cycle);
  AFSD_NUM(enabled);
  AFSD_ENUM(target_mode, TargetMode);
  AFSD_NUM(omega_asked_rpm);
  AFSD_NUM(omega_cmd_rpm);
  AFSD_NUM(omega_measured_rpm);
  AFSD_NUM(omega_limit_rpm);
  AFSD_NUM(u_asked_mm_s);
  AFSD_NUM(u_cmd_mm_s);
  AFSD_NUM(u_measured_mm_s);
  AFSD_NUM(mfr_target_g_s);
  AFSD_NUM(gap_mm);
  AFSD_ENUM(clamp_reason, ClampReason);
  AFSD_ENUM(lifecycle, Lifecycle);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::FeederPrediction& s) {
  nlohmann::json j;
  AFSD_NUM(u_basis_mm_s);
  AFSD_NUM(omega_basis_rpm);
  AFSD_NUM(gap_mm);
  AFSD_STR(powder_name);
  AFSD_NUM(rf);
  AFSD_NUM(rf_crit);
  AFSD_NUM(omega_jam_rpm);
  AFSD_NUM(omega_knee_rpm);
  AFSD_NUM(mfr_g_s);
  AFSD_NUM(nmfr_mm_s);
  AFSD_NUM(margin);
  AFSD_NUM(jam_predicted);
  AFSD_NUM(model_version);
  AFSD_NUM(phi_gap);
  AFSD_NUM(phi_screw_eta);
  AFSD_NUM(phi_gap_fitted);
  AFSD_NUM(phi_gap_points);
  AFSD_NUM(phi_gap_std_error);  // NaN (not fitted) is written as null
  AFSD_NUM(phi_screw_eta_fitted);
  AFSD_NUM(phi_screw_eta_points);
  AFSD_NUM(phi_screw_eta_std_error);
  AFSD_NUM(rf_crit_dem);  // NaN (none) is written as null
  AFSD_NUM(deposited_g_per_mm);
  AFSD_NUM(deposited_g);
  AFSD_NUM(travel_mm);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::DemResult& s) {
  nlohmann::json j;
  AFSD_NUM(case_id);
  AFSD_NUM(request_id);
  AFSD_STR(worker_name);
  AFSD_STR(powder_name);
  AFSD_NUM(u_mm_s);
  AFSD_NUM(omega_rpm);
  AFSD_NUM(gap_mm);
  AFSD_NUM(mfr_g_s);
  AFSD_NUM(nmfr_mm_s);
  AFSD_NUM(phi_cell1_mean);
  AFSD_NUM(phi_cell1_min);
  AFSD_NUM(phi_cell1_max);
  AFSD_NUM(phi_cell2_mean);
  AFSD_NUM(phi_cell2_free_mean);
  AFSD_NUM(base_force_ratio_mean);
  AFSD_NUM(base_force_ratio_max);
  AFSD_NUM(base_force_n_mean);
  AFSD_NUM(screw_torque_n_m_mean);
  AFSD_NUM(loaded_particles_mean);
  AFSD_NUM(mfr_eq12_g_s);
  AFSD_NUM(jammed);
  AFSD_NUM(steady);
  AFSD_NUM(averaged_from_s);
  AFSD_NUM(averaged_to_s);
  AFSD_NUM(particles);
  AFSD_NUM(steps);
  AFSD_NUM(wall_s);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::Alarm& s) {
  nlohmann::json j;
  AFSD_NUM(alarm_id);
  AFSD_ENUM(severity, AlarmSeverity);
  AFSD_NUM(code);
  AFSD_STR(source);
  AFSD_STR(field);
  AFSD_STR(message);
  AFSD_NUM(active);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::LoopHealth& s) {
  nlohmann::json j;
  AFSD_NUM(period_us);
  AFSD_NUM(wake_latency_min_us);
  AFSD_NUM(wake_latency_mean_us);
  AFSD_NUM(wake_latency_p99_us);
  AFSD_NUM(wake_latency_max_us);
  AFSD_NUM(read_mean_us);
  AFSD_NUM(read_max_us);
  AFSD_NUM(update_mean_us);
  AFSD_NUM(update_max_us);
  AFSD_NUM(write_mean_us);
  AFSD_NUM(write_max_us);
  AFSD_NUM(overruns);
  AFSD_NUM(cycles);
  AFSD_ENUM(bus_state, BusState);
  AFSD_NUM(error_counters_known);
  AFSD_NUM(tx_error_count);
  AFSD_NUM(rx_error_count);
  AFSD_NUM(bus_off_restarts);
  AFSD_STR(sched_policy);
  AFSD_NUM(sched_priority);
  AFSD_NUM(memory_locked);
  AFSD_NUM(pdo_length_errors);
  AFSD_NUM(implausible_samples);
  AFSD_NUM(emcy_junk);
  AFSD_NUM(dds_dropped_samples);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::FeederConfiguration& s) {
  nlohmann::json j;
  AFSD_STR(config_file);
  AFSD_STR(powder_name);
  AFSD_NUM(powder_density_kg_m3);
  AFSD_NUM(powder_d50_mm);
  AFSD_NUM(rf_crit);
  AFSD_NUM(funnel_inner_diameter_mm);
  AFSD_NUM(blade_diameter_mm);
  AFSD_NUM(shaft_diameter_mm);
  AFSD_NUM(pitch_mm);
  AFSD_NUM(blade_thickness_mm);
  AFSD_NUM(gap_mm);
  AFSD_NUM(jam_margin_fraction);
  AFSD_NUM(omega_max_rpm);
  AFSD_NUM(u_max_mm_s);
  AFSD_NUM(omega_ramp_rpm_s);
  AFSD_NUM(loop_rate_hz);
  AFSD_NUM(telemetry_rate_hz);
  AFSD_STR(can_interface);
  AFSD_NUM(screw_node_id);
  AFSD_NUM(traverse_node_id);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::FeederCommand& s) {
  nlohmann::json j;
  AFSD_NUM(command_id);
  AFSD_STR(sender);
  AFSD_ENUM(kind, CommandKind);
  AFSD_ENUM(target_mode, TargetMode);
  AFSD_NUM(omega_target_rpm);
  AFSD_NUM(mfr_target_g_s);
  AFSD_NUM(u_target_given);
  AFSD_NUM(u_target_mm_s);
  AFSD_NUM(gap_mm);
  AFSD_STR(powder_name);
  AFSD_NUM(alarm_code);
  AFSD_NUM(node_id);
  AFSD_NUM(sdo_index);
  AFSD_NUM(sdo_sub);
  AFSD_ENUM(sdo_type, SdoType);
  AFSD_NUM(sdo_value);
  AFSD_NUM(time_unix_ns);
  return j;
}

nlohmann::json to_json(const msg::CommandReply& s) {
  nlohmann::json j;
  AFSD_NUM(command_id);
  AFSD_STR(sender);
  AFSD_NUM(accepted);
  AFSD_STR(field);
  AFSD_STR(reason);
  AFSD_NUM(sdo_abort_code);
  AFSD_NUM(sdo_raw);
  AFSD_NUM(sdo_value);
  AFSD_NUM(sdo_size);
  AFSD_STR(sdo_text);
  AFSD_NUM(time_unix_ns);
  return j;
}

#undef AFSD_NUM
#undef AFSD_STR
#undef AFSD_ENUM

}  // namespace afsd::tools
