// The daemon's and tools' configuration: config/afsd-feeder.yaml and config/powders/*.yaml.
// Loading validates everything (see models/yaml/yaml_reader.hpp for the error format); a config that loads is
// consistent: shaft < blade < funnel, blade thickness < pitch, gap > particle size.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "models/feeder/feeder_model.hpp"
#include "models/feeder/mfr_fit.hpp"

namespace afsd::config {

struct PowderConfig {
  std::string name;
  std::string material;
  std::string source_file;
  double d10_mm = 0.0;
  double d90_mm = 0.0;
  double rf_crit_confidence_percent = 0.0;  // as the paper reports it for Table 4
  feeder::PowderPhysics physics;            // density, D50, RF_crit
  feeder::MfrCoefficients mfr;
};

struct ControlConfig {
  double jam_margin_fraction = 0.2;  // omega_cmd <= (1 - margin) * omega_jam
  double omega_max_rpm = 120.0;
  double u_max_mm_s = 30.0;
  double omega_ramp_rpm_s = 60.0;  // rate limit on increases; decreases are immediate
  double loop_rate_hz = 500.0;
  long rt_priority = 80;  // SCHED_FIFO priority of the loop thread, when permitted
};

// Jam detection and the clearing manoeuvre (daemon/control/jam_supervisor.hpp). Optional section.
struct JamConfig {
  double torque_limit_percent = 80.0;     // of rated torque
  double torque_hold_ms = 100.0;          // level above the limit this long means a jam
  double torque_slope_percent_s = 800.0;  // or rising faster than this ...
  double slope_window_ms = 50.0;          // ... over this window
  double stopped_omega_rpm = 0.5;         // |omega| below this: the screw has stopped
  double stop_timeout_ms = 2000.0;        // the screw must stop within this after a jam
  double reverse_rpm = 30.0;
  double reverse_angle_deg = 360.0;  // backwards by this angle (the sim's jam releases at 180)
  double forward_rpm = 30.0;
  double forward_angle_deg = 360.0;
  double resume_factor = 0.7;      // resume at this share of the speed at the jam
  double clean_interval_s = 10.0;  // feeding this long without a jam resets the try count
  long max_tries = 3;
};

// Plausibility of what the drives report (docs/architecture.md section 6.2). Optional section.
struct PlausibilityConfig {
  double screw_speed_max_rpm = 300.0;             // |measured screw speed| beyond this: implausible
  double screw_acceleration_max_rpm_s = 20000.0;  // faster rise from one sample to the next: implausible
  double traverse_speed_max_mm_s = 100.0;
  double traverse_acceleration_max_mm_s2 = 2000.0;
  double torque_max_percent = 350.0;            // either drive
  double torque_slew_max_percent_s = 300000.0;  // either drive: faster change between samples: implausible
  long implausible_in_a_row_max = 10;           // from one drive: bus-integrity alarm, safe stop
  double emcy_max_per_s = 10.0;                 // EMCYs of one drive beyond this in one second: junk
};

struct DriveConfig {
  long node_id = 0;
  double gear_ratio = 1.0;  // motor revolutions per output revolution
  // ASD-A2 profile values docs/architecture.md section 6 marks unconfirmed (optional keys, these defaults).
  double velocity_unit_rpm = 0.1;               // 0x606C / 0x60FF unit (seen for the A2-E)
  double torque_unit_percent = 0.1;             // 0x6077 unit, % of rated torque
  long profile_acceleration_drive_units = 200;  // 0x6083, written at boot
  long profile_deceleration_drive_units = 200;  // 0x6084, written at boot
};

struct TraverseDriveConfig : DriveConfig {
  double lead_mm_per_rev = 5.0;  // traverse travel per output revolution
};

struct CanConfig {
  std::string interface = "sim";  // sim (in-process simulated drives), vcan0, can0, ...
  long bitrate_kbit_s = 1000;
  long recovery_check_interval_ms = 100;  // how often a down interface is re-checked
  // After this long in bus-off the daemon restarts the interface itself (0: never; the kernel's
  // restart-ms, set by the .network file, recovers it).
  long bus_off_restart_ms = 0;
};

// The identity (0x1018) a drive must answer at boot, or it is not enabled. Defaults: an ASD-A2
// (Delta's vendor ID, the product code drivers/asda_a2/asda_a2.hpp assumes), any serial.
struct ExpectedIdentityConfig {
  long vendor_id = 0x000001DD;
  long product_code = 0x000A2000;
  std::optional<long> serial_number;  // none: any
};

// CANopen master timing (drivers/canopen/master.hpp). Optional section; these are the defaults.
struct CanopenConfig {
  long sync_period_us = 2000;  // SYNC on an absolute schedule; targets of both drives per period
  long sdo_timeout_ms = 100;
  long sdo_retries = 2;         // re-sends after a timeout
  long boot_timeout_ms = 2000;  // per boot-up wait: a slow drive needs far more than 20 ms
  long boot_retries = 2;
  long heartbeat_producer_period_ms = 100;   // written to each drive's 0x1017
  long heartbeat_consumer_timeout_ms = 250;  // no heartbeat this long: heartbeat lost
  // The master's own heartbeat, which each drive consumes (0x1016) and quick-stops without (0x6007).
  long master_node_id = 127;                 // must differ from both drives' node_id
  long master_heartbeat_period_ms = 100;     // 0: none, and the drives do not stop by themselves
  long screw_consumer_timeout_ms = 300;      // at least twice the period; not above the traverse's,
  long traverse_consumer_timeout_ms = 400;   // so the screw stops no later than the traverse
  ExpectedIdentityConfig screw_expected;     // canopen.screw_expected_*
  ExpectedIdentityConfig traverse_expected;  // canopen.traverse_expected_*
};

// The simulated drives (afsd-sim-drive, can.interface: sim). Optional section; these are the defaults.
struct SimulationConfig {
  long boot_delay_ms = 300;                  // power-on / NMT reset to boot-up message
  double acceleration_limit_rpm_s = 6000.0;  // motor side
  double quick_stop_deceleration_rpm_s = 20000.0;
  double torque_limit_percent = 300.0;     // drive torque saturation, % of rated
  double overload_torque_percent = 200.0;  // above this for overload_time_ms: AL006
  long overload_time_ms = 500;
  double idle_torque_percent = 5.0;            // screw running empty
  double torque_rise_percent = 10.0;           // screw torque above idle at RF = RF_crit / 2
  double jam_clear_reverse_angle_deg = 180.0;  // backwards turn that clears a jam
  double traverse_friction_torque_percent = 10.0;
  long screw_serial_number = 1;  // each simulated drive's 0x1018 sub 4
  long traverse_serial_number = 2;
  std::string control_socket;  // UNIX datagram socket for fault commands (sim mode); empty: none
};

// DDS bridge (daemon/dds) and the tools that talk to it.
struct DdsConfig {
  long domain_id = 0;
  std::string profile_file;         // Fast DDS XML profile, absolute; empty = Fast DDS defaults
  double telemetry_rate_hz = 50.0;  // drive state, setpoint, prediction: decimated to this rate
  double health_rate_hz = 2.0;      // loop health
  bool clean_shm_on_start = true;   // remove shared-memory files left by crashed participants
  bool ros2_naming = false;         // ROS 2 topic and type names on the wire (dds::Naming::kRos2)
};

// The DEM twin (models/dem/feeder_case.hpp, the daemon's DEM thread). Optional section; these are the
// defaults. Geometry beyond the rig: section is marked ASSUMED where the paper does not give it.
enum class DemMode { kThread, kOff, kRemote };

struct DemConfig {
  DemMode mode = DemMode::kThread;            // thread: in the daemon; off; remote: afsd-dem worker processes over DDS
  std::string outlet = "straight";            // straight | contracting (section 4)
  double funnel_wall_thickness_mm = 2.0;      // ASSUMED: width of the funnel's bottom face the gap is measured from
  double screw_bottom_above_outlet_mm = 4.0;  // ASSUMED: cell I (4 mm high) lies between it and the outlet
  double blade_turns = 3.0;                   // blade length in pitches (3: up to the fill level)
  double fill_height_mm = 28.0;               // ASSUMED: bed level above the outlet kept by the top feed
  double contracting_outlet_diameter_mm = 12.0;  // ASSUMED: outlet of the contracting funnel
  double removal_downstream_mm = 2.0;            // delivered powder removed this far downstream of the funnel
  double duration_s = 1.5;                       // simulated time per operating point (the most, with until_steady)
  double transient_s = 0.1;                      // skipped by the averages
  bool until_steady = true;                      // stop a point once its running means reach a plateau
  double steady_window_s = 0.2;                  // the plateau rule's window (two are compared)
  double steady_tolerance_fraction = 0.05;       // the two windows' MFR and base force agree within this share
  double steady_phi_tolerance = 0.005;           // and their cell I packing within this
  double rayleigh_fraction = 0.2;                // time step as a fraction of the Rayleigh time
  double phi_jam = 0.6;                          // jammed: time-averaged cell I packing fraction above this
  long threads = 1;                              // engine threads of one operating point
  long max_bed_particles = 100000;               // a settled bed needing more is refused before pouring
  double rerun_u_mm_s = 2.0;                     // the point is run again when U moves this much,
  double rerun_omega_rpm = 10.0;                 // or omega this much,
  double rerun_gap_mm = 0.25;                    // or the gap this much
  std::string cache_dir;  // settled beds; empty: $CACHE_DIRECTORY, $XDG_CACHE_HOME/afsd-feeder, ~/.cache/afsd-feeder
  std::string measured_points_file;  // CSV of measured points for the calibration; empty: none
  // The calibration refits a coefficient only from at least this many points on its branch.
  std::size_t calibration_min_points_per_branch = feeder::kDefaultMinPointsPerBranch;
  double remote_timeout_s = 1800.0;  // remote: a request without result this long goes to another worker
};

// The flight recorder and the event log (daemon/recorder, docs/recorder.md). Optional section; these
// are the defaults.
struct RecorderConfig {
  std::string state_dir;         // empty: $STATE_DIRECTORY, $XDG_STATE_HOME/afsd-feeder, ~/.local/state/afsd-feeder
  double window_s = 30.0;        // the recorder keeps the last this many seconds of frames and samples
  long max_recordings = 20;      // recordings kept; the oldest go first
  long max_recordings_mb = 512;  // and all of them together at most this size
  long event_fsync_interval_ms = 100;  // the event log is written and fsync'ed in batches this often
  long event_log_rotate_mb = 16;       // the event log is rotated at this size
  long event_log_files = 5;            // rotated event logs kept besides the present one
  bool operator==(const RecorderConfig&) const = default;
};

struct FeederConfig {
  std::string source_file;
  feeder::ScrewGeometry geometry;
  double gap_mm = 3.0;
  PowderConfig powder;
  ControlConfig control;
  JamConfig jam;
  PlausibilityConfig plausibility;
  CanConfig can;
  CanopenConfig canopen;
  SimulationConfig simulation;
  DriveConfig screw_drive;
  TraverseDriveConfig traverse_drive;
  DdsConfig dds;
  DemConfig dem;
  RecorderConfig recorder;

  feeder::FeederModel model() const { return {geometry, powder.physics, powder.mfr}; }
};

// Default location of the shipped config: the source tree's config/ for a program in the build
// tree's bin/, the installed config (/etc/afsd-feeder for the package) otherwise.
std::filesystem::path default_config_path();

// Where the recorder and the event log write: recorder.state_dir, else $STATE_DIRECTORY (systemd's
// StateDirectory=), $XDG_STATE_HOME/afsd-feeder, ~/.local/state/afsd-feeder. Throws
// std::runtime_error when none of them is set.
std::filesystem::path state_dir(const RecorderConfig& recorder);

// Loads and validates a powder file.
PowderConfig load_powder(const std::filesystem::path& path);

// A powder given by name ("A") is looked up as powders/<name>.yaml beside the config file; anything
// with a '/' or a .yaml suffix is a path.
std::filesystem::path resolve_powder(const std::filesystem::path& config_file, const std::string& name_or_path);

// Loads and validates the feeder config and the powder it names.
FeederConfig load_feeder_config(const std::filesystem::path& path);

// The config with another powder (a name or path, resolved beside the config file as `powder:` is);
// the config unchanged when it names the powder already in use.
FeederConfig with_powder(FeederConfig config, const std::string& name_or_path);

// Throws ConfigError (located at `gap_key` in `config_file`) unless the gap passes the particles.
void check_gap_passes_particles(double gap_mm, const PowderConfig& powder, const std::string& file, int line,
                                const std::string& gap_key);

}  // namespace afsd::config
