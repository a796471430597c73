#include "drivers/from_config.hpp"

namespace afsd::drivers {

namespace {
canopen::ExpectedIdentity expected_identity(const config::ExpectedIdentityConfig& expected) {
  canopen::ExpectedIdentity identity;
  identity.vendor_id = static_cast<std::uint32_t>(expected.vendor_id);
  identity.product_code = static_cast<std::uint32_t>(expected.product_code);
  if (expected.serial_number) identity.serial_number = static_cast<std::uint32_t>(*expected.serial_number);
  return identity;
}

asda_a2::Profile profile(const config::FeederConfig& c, const config::DriveConfig& d, long consumer_timeout_ms,
                         const config::ExpectedIdentityConfig& expected) {
  const config::CanopenConfig& canopen = c.canopen;
  asda_a2::Profile p;
  p.expected_identity = expected_identity(expected);
  p.quick_stop_on_lost_master = canopen.master_heartbeat_period_ms > 0;
  p.master_consumer_timeout = std::chrono::milliseconds(consumer_timeout_ms);
  p.gear_ratio = d.gear_ratio;
  p.velocity_unit_rpm = d.velocity_unit_rpm;
  p.torque_unit_percent = d.torque_unit_percent;
  p.profile_acceleration = static_cast<std::uint32_t>(d.profile_acceleration_drive_units);
  p.profile_deceleration = static_cast<std::uint32_t>(d.profile_deceleration_drive_units);
  p.plausibility.torque_max_percent = c.plausibility.torque_max_percent;
  p.plausibility.torque_slew_max_percent_s = c.plausibility.torque_slew_max_percent_s;
  p.plausibility.sample_period_s = static_cast<double>(c.canopen.sync_period_us) * 1e-6;
  p.plausibility.emcy_max_per_s = c.plausibility.emcy_max_per_s;
  return p;
}

sim::SimDriveConfig sim_drive(const config::DriveConfig& d, const config::SimulationConfig& s, long serial_number) {
  sim::SimDriveConfig c;
  c.node_id = static_cast<canopen::NodeId>(d.node_id);
  c.serial_number = static_cast<std::uint32_t>(serial_number);
  c.velocity_unit_rpm = d.velocity_unit_rpm;
  c.torque_unit_percent = d.torque_unit_percent;
  c.acceleration_limit_rpm_s = s.acceleration_limit_rpm_s;
  c.quick_stop_deceleration_rpm_s = s.quick_stop_deceleration_rpm_s;
  c.boot_delay = std::chrono::milliseconds(s.boot_delay_ms);
  c.torque_limit_percent = s.torque_limit_percent;
  c.overload_torque_percent = s.overload_torque_percent;
  c.overload_time = std::chrono::milliseconds(s.overload_time_ms);
  return c;
}
}  // namespace

can::SocketCanOptions socketcan_options(const config::FeederConfig& c) {
  return {c.can.interface, std::chrono::milliseconds(c.can.recovery_check_interval_ms)};
}

canopen::MasterConfig master_config(const config::FeederConfig& c) {
  canopen::MasterConfig m;
  m.sync_period = std::chrono::microseconds(c.canopen.sync_period_us);
  m.sdo_timeout = std::chrono::milliseconds(c.canopen.sdo_timeout_ms);
  m.sdo_retries = static_cast<int>(c.canopen.sdo_retries);
  m.boot_timeout = std::chrono::milliseconds(c.canopen.boot_timeout_ms);
  m.boot_retries = static_cast<int>(c.canopen.boot_retries);
  m.heartbeat_producer_period = std::chrono::milliseconds(c.canopen.heartbeat_producer_period_ms);
  m.heartbeat_consumer_timeout = std::chrono::milliseconds(c.canopen.heartbeat_consumer_timeout_ms);
  m.master_node_id = static_cast<canopen::NodeId>(c.canopen.master_node_id);
  m.master_heartbeat_period = std::chrono::milliseconds(c.canopen.master_heartbeat_period_ms);
  m.drive_consumer_timeout = std::chrono::milliseconds(c.canopen.screw_consumer_timeout_ms);
  return m;
}

asda_a2::Profile screw_profile(const config::FeederConfig& c) {
  asda_a2::Profile p = profile(c, c.screw_drive, c.canopen.screw_consumer_timeout_ms, c.canopen.screw_expected);
  p.plausibility.speed_max_output_rpm = c.plausibility.screw_speed_max_rpm;
  p.plausibility.acceleration_max_output_rpm_s = c.plausibility.screw_acceleration_max_rpm_s;
  return p;
}

asda_a2::Profile traverse_profile(const config::FeederConfig& c) {
  asda_a2::Profile p =
      profile(c, c.traverse_drive, c.canopen.traverse_consumer_timeout_ms, c.canopen.traverse_expected);
  p.lead_mm_per_rev = c.traverse_drive.lead_mm_per_rev;
  p.plausibility.speed_max_output_rpm = asda_a2::mm_s_to_output_rpm(p, c.plausibility.traverse_speed_max_mm_s);
  p.plausibility.acceleration_max_output_rpm_s =
      asda_a2::mm_s_to_output_rpm(p, c.plausibility.traverse_acceleration_max_mm_s2);
  return p;
}

sim::RigConfig rig_config(const config::FeederConfig& c) {
  sim::RigConfig r;
  r.screw = sim_drive(c.screw_drive, c.simulation, c.simulation.screw_serial_number);
  r.screw.device_name = "ASDA-A2 (simulated screw)";
  r.traverse = sim_drive(c.traverse_drive, c.simulation, c.simulation.traverse_serial_number);
  r.traverse.device_name = "ASDA-A2 (simulated traverse)";
  r.screw_load.gap_mm = c.gap_mm;
  r.screw_load.screw_gear_ratio = c.screw_drive.gear_ratio;
  r.screw_load.traverse_gear_ratio = c.traverse_drive.gear_ratio;
  r.screw_load.traverse_lead_mm_per_rev = c.traverse_drive.lead_mm_per_rev;
  r.screw_load.idle_torque_percent = c.simulation.idle_torque_percent;
  r.screw_load.torque_rise_percent = c.simulation.torque_rise_percent;
  r.screw_load.jam_torque_percent = c.simulation.torque_limit_percent;
  r.screw_load.jam_clear_reverse_angle_deg = c.simulation.jam_clear_reverse_angle_deg;
  r.traverse_friction_torque_percent = c.simulation.traverse_friction_torque_percent;
  return r;
}

}  // namespace afsd::drivers
