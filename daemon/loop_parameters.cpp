#include "daemon/loop_parameters.hpp"

#include <algorithm>
#include <filesystem>
#include <vector>

#include "models/yaml/yaml_reader.hpp"

namespace afsd::daemon {

namespace {

PowderEntry entry_of(const config::PowderConfig& p) {
  PowderEntry e;
  e.name.set(p.name);
  e.physics = p.physics;
  e.mfr = p.mfr;
  return e;
}

}  // namespace

LoopParameters make_loop_parameters(const config::FeederConfig& config, std::uint32_t version) {
  LoopParameters p;
  p.version = version;
  p.geometry = config.geometry;
  p.gap_mm = config.gap_mm;

  // The configured powder first, then every other powder file beside the config (by file name).
  p.powders[0] = entry_of(config.powder);
  p.powder_count = 1;
  const std::filesystem::path dir = std::filesystem::path(config.source_file).parent_path() / "powders";
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(dir)) {
    for (const auto& f : std::filesystem::directory_iterator(dir)) {
      if (f.path().extension() == ".yaml") files.push_back(f.path());
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const config::PowderConfig powder = config::load_powder(f);
    if (p.find_powder(powder.name) < p.powder_count) continue;
    if (p.powder_count == LoopParameters::kMaxPowders) {
      throw config::ConfigError(
          f.string(), 0, "",
          "more than " + std::to_string(LoopParameters::kMaxPowders) + " powder files in " + dir.string());
    }
    p.powders[p.powder_count++] = entry_of(powder);
  }
  p.powder_index = 0;

  p.limits.jam_margin_fraction = config.control.jam_margin_fraction;
  p.limits.omega_max_rpm = config.control.omega_max_rpm;
  p.limits.u_max_mm_s = config.control.u_max_mm_s;
  p.limits.omega_ramp_rpm_s = config.control.omega_ramp_rpm_s;
  p.limits.stopped_omega_rpm = config.jam.stopped_omega_rpm;
  p.jam.torque_limit_percent = config.jam.torque_limit_percent;
  p.jam.torque_hold_ms = config.jam.torque_hold_ms;
  p.jam.torque_slope_percent_s = config.jam.torque_slope_percent_s;
  p.jam.slope_window_ms = config.jam.slope_window_ms;
  p.jam.stopped_omega_rpm = config.jam.stopped_omega_rpm;
  p.jam.stop_timeout_ms = config.jam.stop_timeout_ms;
  p.jam.reverse_rpm = config.jam.reverse_rpm;
  p.jam.reverse_angle_deg = config.jam.reverse_angle_deg;
  p.jam.forward_rpm = config.jam.forward_rpm;
  p.jam.forward_angle_deg = config.jam.forward_angle_deg;
  p.jam.resume_factor = config.jam.resume_factor;
  p.jam.clean_interval_s = config.jam.clean_interval_s;
  p.jam.max_tries = config.jam.max_tries;
  p.telemetry_rate_hz = config.dds.telemetry_rate_hz;
  p.health_rate_hz = config.dds.health_rate_hz;
  return p;
}

}  // namespace afsd::daemon
