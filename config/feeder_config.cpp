#include "config/feeder_config.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "models/yaml/yaml_reader.hpp"

namespace afsd::config {

namespace {

// Physical bounds that catch typos (a diameter in m, a speed in mm/min) without limiting real rigs.
constexpr Range kDiameterMm{0.0, 500.0, "mm", true};
constexpr Range kLengthMm{0.0, 200.0, "mm", true};
constexpr Range kFraction{0.0, 1.0, "", true};

std::string number_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

feeder::ScrewGeometry read_geometry(YamlMap& rig) {
  feeder::ScrewGeometry g;
  g.funnel_inner_diameter_mm = rig.number("funnel_inner_diameter_mm", kDiameterMm);
  g.blade_diameter_mm = rig.number("blade_diameter_mm", kDiameterMm);
  g.shaft_diameter_mm = rig.number("shaft_diameter_mm", kDiameterMm);
  g.pitch_mm = rig.number("pitch_mm", kLengthMm);
  g.blade_thickness_mm = rig.number("blade_thickness_mm", kLengthMm);
  if (g.shaft_diameter_mm >= g.blade_diameter_mm) {
    throw rig.error("shaft_diameter_mm", number_text(g.shaft_diameter_mm) +
                                             " mm must be smaller than blade_diameter_mm " +
                                             number_text(g.blade_diameter_mm) + " mm");
  }
  if (g.blade_diameter_mm > g.funnel_inner_diameter_mm) {
    throw rig.error("blade_diameter_mm", number_text(g.blade_diameter_mm) +
                                             " mm must not exceed funnel_inner_diameter_mm " +
                                             number_text(g.funnel_inner_diameter_mm) + " mm");
  }
  if (g.blade_thickness_mm >= g.pitch_mm) {
    throw rig.error("blade_thickness_mm", number_text(g.blade_thickness_mm) + " mm must be smaller than pitch_mm " +
                                              number_text(g.pitch_mm) + " mm (the effective pitch p - t_s > 0)");
  }
  return g;
}

// Keys added with the CAN stack are optional: a file written before them keeps loading, with the
// documented defaults. When present they are validated like every other key.
double optional_number(YamlMap& m, const std::string& key, const Range& range, double fallback) {
  return m.has(key) ? m.number(key, range) : fallback;
}
long optional_integer(YamlMap& m, const std::string& key, long min, long max, long fallback) {
  return m.has(key) ? m.integer(key, min, max) : fallback;
}

void read_drive_profile(YamlMap& drive, DriveConfig& d) {
  d.velocity_unit_rpm = optional_number(drive, "velocity_unit_rpm", {0.0, 100.0, "rpm", true}, d.velocity_unit_rpm);
  d.torque_unit_percent = optional_number(drive, "torque_unit_percent", {0.0, 100.0, "%", true}, d.torque_unit_percent);
  d.profile_acceleration_drive_units =
      optional_integer(drive, "profile_acceleration_drive_units", 1, 0xFFFFFFFFL, d.profile_acceleration_drive_units);
  d.profile_deceleration_drive_units =
      optional_integer(drive, "profile_deceleration_drive_units", 1, 0xFFFFFFFFL, d.profile_deceleration_drive_units);
}

CanopenConfig read_canopen(YamlMap& root, double loop_rate_hz, long screw_node_id, long traverse_node_id) {
  CanopenConfig c;
  if (!root.has("canopen")) return c;
  YamlMap m = root.map("canopen");
  c.sync_period_us = optional_integer(m, "sync_period_us", 250, 100000, c.sync_period_us);
  // One SYNC per loop cycle at most: a shorter period would miss SYNCs every cycle.
  if (static_cast<double>(c.sync_period_us) < 1e6 / loop_rate_hz - 1.0) {
    throw m.error("sync_period_us", std::to_string(c.sync_period_us) +
                                        " us is shorter than one loop period (control.loop_rate_hz " +
                                        number_text(loop_rate_hz) + " Hz): the loop sends at most one SYNC per cycle");
  }
  c.sdo_timeout_ms = optional_integer(m, "sdo_timeout_ms", 1, 60000, c.sdo_timeout_ms);
  c.sdo_retries = optional_integer(m, "sdo_retries", 0, 100, c.sdo_retries);
  c.boot_timeout_ms = optional_integer(m, "boot_timeout_ms", 10, 600000, c.boot_timeout_ms);
  c.boot_retries = optional_integer(m, "boot_retries", 0, 100, c.boot_retries);
  c.heartbeat_producer_period_ms =
      optional_integer(m, "heartbeat_producer_period_ms", 0, 65535, c.heartbeat_producer_period_ms);
  c.heartbeat_consumer_timeout_ms =
      optional_integer(m, "heartbeat_consumer_timeout_ms", 1, 600000, c.heartbeat_consumer_timeout_ms);
  if (c.heartbeat_producer_period_ms > 0 && c.heartbeat_consumer_timeout_ms <= c.heartbeat_producer_period_ms) {
    throw m.error("heartbeat_consumer_timeout_ms",
                  std::to_string(c.heartbeat_consumer_timeout_ms) + " ms must exceed heartbeat_producer_period_ms " +
                      std::to_string(c.heartbeat_producer_period_ms) + " ms, or every heartbeat would arrive late");
  }
  c.master_node_id = optional_integer(m, "master_node_id", 1, 127, c.master_node_id);
  for (const auto& [drive, id] : {std::pair{"screw", screw_node_id}, std::pair{"traverse", traverse_node_id}}) {
    if (c.master_node_id == id) {
      throw m.error("master_node_id", std::to_string(c.master_node_id) + " is already drives." + drive +
                                          ".node_id; the master needs a node ID of its own");
    }
  }
  c.master_heartbeat_period_ms =
      optional_integer(m, "master_heartbeat_period_ms", 0, 10000, c.master_heartbeat_period_ms);
  c.screw_consumer_timeout_ms = optional_integer(m, "screw_consumer_timeout_ms", 1, 65535, c.screw_consumer_timeout_ms);
  c.traverse_consumer_timeout_ms =
      optional_integer(m, "traverse_consumer_timeout_ms", 1, 65535, c.traverse_consumer_timeout_ms);
  if (c.master_heartbeat_period_ms > 0) {
    for (const auto& [key, timeout_ms] : {std::pair{"screw_consumer_timeout_ms", c.screw_consumer_timeout_ms},
                                          std::pair{"traverse_consumer_timeout_ms", c.traverse_consumer_timeout_ms}}) {
      if (timeout_ms < 2 * c.master_heartbeat_period_ms) {
        throw m.error(key, std::to_string(timeout_ms) + " ms must be at least twice master_heartbeat_period_ms " +
                               std::to_string(c.master_heartbeat_period_ms) +
                               " ms, so one late heartbeat does not stop the drives");
      }
    }
    if (c.traverse_consumer_timeout_ms < c.screw_consumer_timeout_ms) {
      throw m.error("traverse_consumer_timeout_ms",
                    std::to_string(c.traverse_consumer_timeout_ms) +
                        " ms must not be below screw_consumer_timeout_ms " +
                        std::to_string(c.screw_consumer_timeout_ms) +
                        " ms: without the master the screw must stop no later than the traverse");
    }
  }
  // Identity: hex (0x1DD) or decimal, as a drive's manual or 0x1018 read-out gives it.
  for (auto& [role, expected] : {std::pair<const char*, ExpectedIdentityConfig*>{"screw", &c.screw_expected},
                                 std::pair<const char*, ExpectedIdentityConfig*>{"traverse", &c.traverse_expected}}) {
    const std::string prefix = std::string(role) + "_expected_";
    expected->vendor_id = optional_integer(m, prefix + "vendor_id", 0, 0xFFFFFFFFL, expected->vendor_id);
    expected->product_code = optional_integer(m, prefix + "product_code", 0, 0xFFFFFFFFL, expected->product_code);
    if (m.has(prefix + "serial_number")) expected->serial_number = m.integer(prefix + "serial_number", 0, 0xFFFFFFFFL);
  }
  m.finish();
  return c;
}

JamConfig read_jam(YamlMap& root) {
  JamConfig c;
  if (!root.has("jam")) return c;
  YamlMap m = root.map("jam");
  c.torque_limit_percent = optional_number(m, "torque_limit_percent", {0.0, 1000.0, "%", true}, c.torque_limit_percent);
  c.torque_hold_ms = optional_number(m, "torque_hold_ms", {0.0, 10000.0, "ms"}, c.torque_hold_ms);
  c.torque_slope_percent_s =
      optional_number(m, "torque_slope_percent_s", {0.0, 1e6, "%/s", true}, c.torque_slope_percent_s);
  // The supervisor keeps 1024 torque samples: one second at the fastest loop rate.
  c.slope_window_ms = optional_number(m, "slope_window_ms", {1.0, 1000.0, "ms"}, c.slope_window_ms);
  c.stopped_omega_rpm = optional_number(m, "stopped_omega_rpm", {0.0, 100.0, "rpm", true}, c.stopped_omega_rpm);
  c.stop_timeout_ms = optional_number(m, "stop_timeout_ms", {1.0, 60000.0, "ms"}, c.stop_timeout_ms);
  c.reverse_rpm = optional_number(m, "reverse_rpm", {0.0, 3000.0, "rpm", true}, c.reverse_rpm);
  c.reverse_angle_deg = optional_number(m, "reverse_angle_deg", {0.0, 36000.0, "deg", true}, c.reverse_angle_deg);
  c.forward_rpm = optional_number(m, "forward_rpm", {0.0, 3000.0, "rpm", true}, c.forward_rpm);
  c.forward_angle_deg = optional_number(m, "forward_angle_deg", {0.0, 36000.0, "deg"}, c.forward_angle_deg);
  c.resume_factor = optional_number(m, "resume_factor", {0.0, 1.0, "", true}, c.resume_factor);
  c.clean_interval_s = optional_number(m, "clean_interval_s", {0.0, 3600.0, "s"}, c.clean_interval_s);
  c.max_tries = optional_integer(m, "max_tries", 0, 100, c.max_tries);
  m.finish();
  return c;
}

// Read after the control, drives, simulation and jam sections: a limit below what the rig does by
// design would drop its real samples.
PlausibilityConfig read_plausibility(YamlMap& root, const FeederConfig& f) {
  PlausibilityConfig c;
  if (!root.has("plausibility")) return c;
  YamlMap m = root.map("plausibility");
  auto at_least = [&m](const char* key, double value, double minimum, const std::string& what) {
    if (value < minimum) {
      throw m.error(key, number_text(value) + " is below " + what + " " + number_text(minimum) +
                             ": the rig's real samples would count as implausible");
    }
  };
  c.screw_speed_max_rpm =
      optional_number(m, "screw_speed_max_rpm", {0.0, 100000.0, "rpm", true}, c.screw_speed_max_rpm);
  at_least("screw_speed_max_rpm", c.screw_speed_max_rpm,
           std::max({f.control.omega_max_rpm, f.jam.reverse_rpm, f.jam.forward_rpm}),
           "the fastest the screw is commanded (control.omega_max_rpm, jam.reverse_rpm, jam.forward_rpm)");
  c.screw_acceleration_max_rpm_s =
      optional_number(m, "screw_acceleration_max_rpm_s", {0.0, 1e7, "rpm/s", true}, c.screw_acceleration_max_rpm_s);
  at_least("screw_acceleration_max_rpm_s", c.screw_acceleration_max_rpm_s,
           f.simulation.acceleration_limit_rpm_s / f.screw_drive.gear_ratio,
           "the simulated drive's ramp (simulation.acceleration_limit_rpm_s at the screw)");
  c.traverse_speed_max_mm_s =
      optional_number(m, "traverse_speed_max_mm_s", {0.0, 100000.0, "mm/s", true}, c.traverse_speed_max_mm_s);
  at_least("traverse_speed_max_mm_s", c.traverse_speed_max_mm_s, f.control.u_max_mm_s, "control.u_max_mm_s");
  c.traverse_acceleration_max_mm_s2 = optional_number(m, "traverse_acceleration_max_mm_s2", {0.0, 1e7, "mm/s^2", true},
                                                      c.traverse_acceleration_max_mm_s2);
  at_least(
      "traverse_acceleration_max_mm_s2", c.traverse_acceleration_max_mm_s2,
      f.simulation.acceleration_limit_rpm_s / f.traverse_drive.gear_ratio / 60.0 * f.traverse_drive.lead_mm_per_rev,
      "the simulated drive's ramp (simulation.acceleration_limit_rpm_s at the traverse)");
  c.torque_max_percent = optional_number(m, "torque_max_percent", {0.0, 3276.7, "%", true}, c.torque_max_percent);
  at_least("torque_max_percent", c.torque_max_percent, f.simulation.torque_limit_percent,
           "the drives' saturation (simulation.torque_limit_percent)");
  c.torque_slew_max_percent_s =
      optional_number(m, "torque_slew_max_percent_s", {0.0, 1e9, "%/s", true}, c.torque_slew_max_percent_s);
  c.implausible_in_a_row_max = optional_integer(m, "implausible_in_a_row_max", 1, 100000, c.implausible_in_a_row_max);
  c.emcy_max_per_s = optional_number(m, "emcy_max_per_s", {0.0, 10000.0, "1/s", true}, c.emcy_max_per_s);
  m.finish();
  return c;
}

SimulationConfig read_simulation(YamlMap& root) {
  SimulationConfig c;
  if (!root.has("simulation")) return c;
  YamlMap m = root.map("simulation");
  constexpr Range kTorquePercent{0.0, 1000.0, "%"};
  c.boot_delay_ms = optional_integer(m, "boot_delay_ms", 0, 60000, c.boot_delay_ms);
  c.acceleration_limit_rpm_s =
      optional_number(m, "acceleration_limit_rpm_s", {0.0, 1e6, "rpm/s", true}, c.acceleration_limit_rpm_s);
  c.quick_stop_deceleration_rpm_s =
      optional_number(m, "quick_stop_deceleration_rpm_s", {0.0, 1e6, "rpm/s", true}, c.quick_stop_deceleration_rpm_s);
  c.torque_limit_percent = optional_number(m, "torque_limit_percent", {0.0, 1000.0, "%", true}, c.torque_limit_percent);
  c.overload_torque_percent =
      optional_number(m, "overload_torque_percent", {0.0, 1000.0, "%", true}, c.overload_torque_percent);
  if (c.overload_torque_percent > c.torque_limit_percent) {
    throw m.error("overload_torque_percent", number_text(c.overload_torque_percent) +
                                                 " % exceeds torque_limit_percent " +
                                                 number_text(c.torque_limit_percent) +
                                                 " %: the drive could never reach it, so a jam would never trip AL006");
  }
  c.overload_time_ms = optional_integer(m, "overload_time_ms", 1, 600000, c.overload_time_ms);
  c.idle_torque_percent = optional_number(m, "idle_torque_percent", kTorquePercent, c.idle_torque_percent);
  c.torque_rise_percent = optional_number(m, "torque_rise_percent", kTorquePercent, c.torque_rise_percent);
  c.jam_clear_reverse_angle_deg =
      optional_number(m, "jam_clear_reverse_angle_deg", {0.0, 36000.0, "deg", true}, c.jam_clear_reverse_angle_deg);
  c.traverse_friction_torque_percent =
      optional_number(m, "traverse_friction_torque_percent", kTorquePercent, c.traverse_friction_torque_percent);
  c.screw_serial_number = optional_integer(m, "screw_serial_number", 0, 0xFFFFFFFFL, c.screw_serial_number);
  c.traverse_serial_number = optional_integer(m, "traverse_serial_number", 0, 0xFFFFFFFFL, c.traverse_serial_number);
  if (m.has("control_socket")) c.control_socket = m.text("control_socket");
  m.finish();
  return c;
}

RecorderConfig read_recorder(YamlMap& root, const std::filesystem::path& config_file) {
  RecorderConfig c;
  if (!root.has("recorder")) return c;
  YamlMap m = root.map("recorder");
  if (m.has("state_dir")) {
    const std::filesystem::path p(m.text("state_dir"));  // relative to the config file, like dem.cache_dir
    c.state_dir = (p.is_absolute() ? p : config_file.parent_path() / p).lexically_normal().string();
  }
  c.window_s = optional_number(m, "window_s", {1.0, 600.0, "s"}, c.window_s);
  c.max_recordings = optional_integer(m, "max_recordings", 1, 10000, c.max_recordings);
  c.max_recordings_mb = optional_integer(m, "max_recordings_mb", 1, 1000000, c.max_recordings_mb);
  c.event_fsync_interval_ms = optional_integer(m, "event_fsync_interval_ms", 1, 10000, c.event_fsync_interval_ms);
  c.event_log_rotate_mb = optional_integer(m, "event_log_rotate_mb", 1, 100000, c.event_log_rotate_mb);
  c.event_log_files = optional_integer(m, "event_log_files", 1, 1000, c.event_log_files);
  m.finish();
  return c;
}

}  // namespace

std::filesystem::path state_dir(const RecorderConfig& recorder) {
  if (!recorder.state_dir.empty()) return recorder.state_dir;
  if (const char* d = std::getenv("STATE_DIRECTORY"); d != nullptr && *d != '\0') {
    // systemd passes a colon-separated list when StateDirectory= names several; ours is the first.
    const std::string dirs(d);
    return dirs.substr(0, dirs.find(':'));
  }
  if (const char* d = std::getenv("XDG_STATE_HOME"); d != nullptr && *d != '\0') {
    return std::filesystem::path(d) / "afsd-feeder";
  }
  if (const char* d = std::getenv("HOME"); d != nullptr && *d != '\0') {
    return std::filesystem::path(d) / ".local" / "state" / "afsd-feeder";
  }
  throw std::runtime_error("recorder.state_dir: not set and neither STATE_DIRECTORY, XDG_STATE_HOME nor HOME is");
}

// A program run from the build tree reads the source tree's config/, an installed one the installed
// config (docs/install.md): the rule is where the running executable lies.
std::filesystem::path default_config_path() {
  std::error_code error;
  const std::filesystem::path executable = std::filesystem::read_symlink("/proc/self/exe", error);
  const bool in_build_tree = !error && executable.parent_path() == std::filesystem::path(AFSD_BUILD_BIN_DIR);
  return std::filesystem::path(in_build_tree ? AFSD_CONFIG_DIR : AFSD_INSTALLED_CONFIG_DIR) / "afsd-feeder.yaml";
}

PowderConfig load_powder(const std::filesystem::path& path) {
  YamlMap root = YamlMap::load_file(path.string());
  PowderConfig p;
  p.source_file = path.string();
  p.name = root.text("name");
  p.material = root.text("material");
  p.physics.density_kg_m3 = root.number("density_kg_m3", {1.0, 25000.0, "kg/m^3"});
  p.d10_mm = root.number("d10_mm", {0.0, 20.0, "mm", true});
  p.physics.particle_size_mm = root.number("d50_mm", {0.0, 20.0, "mm", true});
  p.d90_mm = root.number("d90_mm", {0.0, 20.0, "mm", true});
  if (!(p.d10_mm <= p.physics.particle_size_mm && p.physics.particle_size_mm <= p.d90_mm)) {
    throw root.error("d50_mm", "sizes must satisfy d10_mm <= d50_mm <= d90_mm (got " + number_text(p.d10_mm) + ", " +
                                   number_text(p.physics.particle_size_mm) + ", " + number_text(p.d90_mm) + ")");
  }
  p.physics.rf_crit = root.number("rf_crit", {0.0, 1000.0, "", true});
  p.rf_crit_confidence_percent = root.number("rf_crit_confidence_percent", {0.0, 100.0, "%"});
  YamlMap mfr = root.map("mfr_model");
  p.mfr.phi_gap = mfr.number("phi_gap", kFraction);
  p.mfr.phi_screw_eta = mfr.number("phi_screw_eta", kFraction);
  p.mfr.knee_smoothing = mfr.number("knee_smoothing", {0.0, 2.0, ""});
  mfr.finish();
  root.finish();
  return p;
}

std::filesystem::path resolve_powder(const std::filesystem::path& config_file, const std::string& name_or_path) {
  std::filesystem::path given(name_or_path);
  if (name_or_path.find('/') != std::string::npos || given.extension() == ".yaml") return given;
  return config_file.parent_path() / "powders" / (name_or_path + ".yaml");
}

void check_gap_passes_particles(double gap_mm, const PowderConfig& powder, const std::string& file, int line,
                                const std::string& gap_key) {
  if (gap_mm <= powder.physics.particle_size_mm) {
    throw ConfigError(file, line, gap_key,
                      number_text(gap_mm) + " mm must exceed the particle size d50_mm " +
                          number_text(powder.physics.particle_size_mm) + " mm of powder " + powder.name + " (" +
                          powder.source_file + "): no powder passes a smaller gap");
  }
}

DemConfig read_dem(YamlMap& root, const std::filesystem::path& config_file, const FeederConfig& c) {
  DemConfig d;
  if (!root.has("dem")) return d;
  YamlMap m = root.map("dem");
  if (m.has("mode")) {
    const std::string mode = m.choice("mode", {"thread", "off", "remote"});
    d.mode = mode == "thread" ? DemMode::kThread : (mode == "off" ? DemMode::kOff : DemMode::kRemote);
  }
  if (m.has("outlet")) d.outlet = m.choice("outlet", {"straight", "contracting"});
  d.funnel_wall_thickness_mm =
      optional_number(m, "funnel_wall_thickness_mm", {0.0, 20.0, "mm", true}, d.funnel_wall_thickness_mm);
  d.screw_bottom_above_outlet_mm =
      optional_number(m, "screw_bottom_above_outlet_mm", {0.0, 100.0, "mm"}, d.screw_bottom_above_outlet_mm);
  d.blade_turns = optional_number(m, "blade_turns", {0.0, 50.0, "", true}, d.blade_turns);
  d.fill_height_mm = optional_number(m, "fill_height_mm", {0.0, 500.0, "mm", true}, d.fill_height_mm);
  if (d.fill_height_mm <= d.screw_bottom_above_outlet_mm) {
    throw m.error("fill_height_mm", number_text(d.fill_height_mm) + " mm must exceed screw_bottom_above_outlet_mm " +
                                        number_text(d.screw_bottom_above_outlet_mm) + " mm: the screw would run empty");
  }
  d.contracting_outlet_diameter_mm =
      optional_number(m, "contracting_outlet_diameter_mm", kDiameterMm, d.contracting_outlet_diameter_mm);
  if (d.contracting_outlet_diameter_mm > c.geometry.funnel_inner_diameter_mm) {
    throw m.error("contracting_outlet_diameter_mm", number_text(d.contracting_outlet_diameter_mm) +
                                                        " mm must not exceed rig.funnel_inner_diameter_mm " +
                                                        number_text(c.geometry.funnel_inner_diameter_mm) + " mm");
  }
  if (d.outlet == "contracting" && d.contracting_outlet_diameter_mm <= c.powder.d90_mm * 2.0) {
    throw m.error("contracting_outlet_diameter_mm", number_text(d.contracting_outlet_diameter_mm) +
                                                        " mm must exceed twice the powder's d90_mm " +
                                                        number_text(c.powder.d90_mm) + " mm");
  }
  d.removal_downstream_mm =
      optional_number(m, "removal_downstream_mm", {0.0, 100.0, "mm", true}, d.removal_downstream_mm);
  d.duration_s = optional_number(m, "duration_s", {0.0, 100.0, "s", true}, d.duration_s);
  d.transient_s = optional_number(m, "transient_s", {0.0, 100.0, "s"}, d.transient_s);
  if (d.transient_s >= d.duration_s) {
    throw m.error("transient_s", number_text(d.transient_s) + " s must be shorter than duration_s " +
                                     number_text(d.duration_s) + " s: nothing would be averaged");
  }
  if (m.has("until_steady")) d.until_steady = m.boolean("until_steady");
  d.steady_window_s = optional_number(m, "steady_window_s", {0.0, 50.0, "s", true}, d.steady_window_s);
  if (d.until_steady && 2.0 * d.steady_window_s > d.duration_s - d.transient_s) {
    throw m.error("steady_window_s", number_text(d.steady_window_s) +
                                         " s must be at most (duration_s - transient_s) / 2 = " +
                                         number_text(0.5 * (d.duration_s - d.transient_s)) +
                                         " s: the plateau rule compares two windows after the transient");
  }
  d.steady_tolerance_fraction =
      optional_number(m, "steady_tolerance_fraction", {0.0, 0.5, "", true}, d.steady_tolerance_fraction);
  d.steady_phi_tolerance = optional_number(m, "steady_phi_tolerance", {0.0, 0.05, "", true}, d.steady_phi_tolerance);
  d.rayleigh_fraction = optional_number(m, "rayleigh_fraction", {0.0, 1.0, "", true}, d.rayleigh_fraction);
  d.phi_jam = optional_number(m, "phi_jam", {0.0, 0.74, "", true}, d.phi_jam);
  d.threads = optional_integer(m, "threads", 1, 256, d.threads);
  d.max_bed_particles = optional_integer(m, "max_bed_particles", 100, 100000000, d.max_bed_particles);
  d.rerun_u_mm_s = optional_number(m, "rerun_u_mm_s", {0.0, 1000.0, "mm/s", true}, d.rerun_u_mm_s);
  d.rerun_omega_rpm = optional_number(m, "rerun_omega_rpm", {0.0, 3000.0, "rpm", true}, d.rerun_omega_rpm);
  d.rerun_gap_mm = optional_number(m, "rerun_gap_mm", {0.0, 50.0, "mm", true}, d.rerun_gap_mm);
  // Paths are relative to the config file, like dds.profile_file.
  auto resolve = [&](const std::string& key) {
    const std::filesystem::path p(m.text(key));
    return (p.is_absolute() ? p : config_file.parent_path() / p).lexically_normal().string();
  };
  if (m.has("cache_dir")) d.cache_dir = resolve("cache_dir");
  if (m.has("measured_points_file")) d.measured_points_file = resolve("measured_points_file");
  d.remote_timeout_s = optional_number(m, "remote_timeout_s", {0.0, 86400.0, "s", true}, d.remote_timeout_s);
  // The calibration's guard against too few points (models/feeder/mfr_fit.hpp).
  d.calibration_min_points_per_branch = static_cast<std::size_t>(optional_integer(
      m, "calibration_min_points_per_branch", 1, 100000, static_cast<long>(d.calibration_min_points_per_branch)));
  m.finish();
  return d;
}

FeederConfig with_powder(FeederConfig config, const std::string& name_or_path) {
  if (name_or_path != config.powder.name) config.powder = load_powder(resolve_powder(config.source_file, name_or_path));
  return config;
}

FeederConfig load_feeder_config(const std::filesystem::path& path) {
  YamlMap root = YamlMap::load_file(path.string());
  FeederConfig c;
  c.source_file = path.string();

  YamlMap rig = root.map("rig");
  c.geometry = read_geometry(rig);
  c.gap_mm = rig.number("gap_mm", {0.0, 50.0, "mm", true});
  rig.finish();

  const std::string powder_name = root.text("powder");
  const std::filesystem::path powder_path = resolve_powder(path, powder_name);
  try {
    c.powder = load_powder(powder_path);
  } catch (const ConfigError& e) {
    throw root.error("powder",
                     "powder '" + powder_name + "' (" + powder_path.string() + ") does not load: " + e.what());
  }
  const ConfigError gap_location = rig.error("gap_mm", "");
  check_gap_passes_particles(c.gap_mm, c.powder, gap_location.file(), gap_location.line(), gap_location.key());

  YamlMap control = root.map("control");
  c.control.jam_margin_fraction = control.number("jam_margin_fraction", {0.0, 0.9, ""});
  c.control.omega_max_rpm = control.number("omega_max_rpm", {0.0, 3000.0, "rpm", true});
  c.control.u_max_mm_s = control.number("u_max_mm_s", {0.0, 1000.0, "mm/s", true});
  c.control.omega_ramp_rpm_s = control.number("omega_ramp_rpm_s", {0.0, 100000.0, "rpm/s", true});
  c.control.loop_rate_hz = control.number("loop_rate_hz", {10.0, 1000.0, "Hz"});
  c.control.rt_priority = optional_integer(control, "rt_priority", 1, 99, c.control.rt_priority);
  control.finish();

  YamlMap can = root.map("can");
  c.can.interface = can.text("interface");
  c.can.bitrate_kbit_s = can.integer("bitrate_kbit_s", 125, 1000);
  c.can.recovery_check_interval_ms =
      optional_integer(can, "recovery_check_interval_ms", 10, 60000, c.can.recovery_check_interval_ms);
  c.can.bus_off_restart_ms = optional_integer(can, "bus_off_restart_ms", 0, 60000, c.can.bus_off_restart_ms);
  can.finish();

  YamlMap drives = root.map("drives");
  YamlMap screw = drives.map("screw");
  c.screw_drive.node_id = screw.integer("node_id", 1, 127);
  c.screw_drive.gear_ratio = screw.number("gear_ratio", {0.0, 1000.0, "", true});
  read_drive_profile(screw, c.screw_drive);
  screw.finish();
  YamlMap traverse = drives.map("traverse");
  c.traverse_drive.node_id = traverse.integer("node_id", 1, 127);
  c.traverse_drive.gear_ratio = traverse.number("gear_ratio", {0.0, 1000.0, "", true});
  c.traverse_drive.lead_mm_per_rev = traverse.number("lead_mm_per_rev", {0.0, 1000.0, "mm", true});
  read_drive_profile(traverse, c.traverse_drive);
  traverse.finish();
  if (c.traverse_drive.node_id == c.screw_drive.node_id) {
    throw traverse.error("node_id", std::to_string(c.traverse_drive.node_id) +
                                        " is already the screw drive's node_id; the two drives need distinct IDs");
  }
  drives.finish();

  c.canopen = read_canopen(root, c.control.loop_rate_hz, c.screw_drive.node_id, c.traverse_drive.node_id);
  c.simulation = read_simulation(root);
  c.jam = read_jam(root);
  c.plausibility = read_plausibility(root, c);
  c.dem = read_dem(root, path, c);
  c.recorder = read_recorder(root, path);

  YamlMap dds = root.map("dds");
  c.dds.domain_id = dds.integer("domain_id", 0, 232);  // 232: the highest ID the RTPS UDP port formula allows
  if (dds.has("profile_file")) {
    // Relative to the config file, so a config directory can be moved as a whole. Its content is
    // Fast DDS's to judge: the bridge reports a file that does not load, by name.
    const std::filesystem::path profile(dds.text("profile_file"));
    c.dds.profile_file = (profile.is_absolute() ? profile : path.parent_path() / profile).lexically_normal().string();
  }
  c.dds.telemetry_rate_hz = dds.number("telemetry_rate_hz", {0.0, 1000.0, "Hz", true});
  if (c.dds.telemetry_rate_hz > c.control.loop_rate_hz) {
    throw dds.error("telemetry_rate_hz", number_text(c.dds.telemetry_rate_hz) +
                                             " Hz must not exceed control.loop_rate_hz " +
                                             number_text(c.control.loop_rate_hz) + " Hz: no sample is newer");
  }
  c.dds.health_rate_hz = dds.number("health_rate_hz", {0.0, 100.0, "Hz", true});
  c.dds.clean_shm_on_start = dds.boolean("clean_shm_on_start");
  // Optional, so that a config written before it still loads.
  if (dds.has("ros2_naming")) c.dds.ros2_naming = dds.boolean("ros2_naming");
  dds.finish();

  root.finish();
  return c;
}

}  // namespace afsd::config
