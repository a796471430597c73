#include "tools/web/metrics.hpp"

#include <prometheus/metric_family.h>
#include <prometheus/text_serializer.h>

#include <cstdio>
#include <deque>
#include <numbers>
#include <sstream>
#include <vector>

namespace afsd::web {

namespace {

using prometheus::ClientMetric;
using prometheus::MetricFamily;
using prometheus::MetricType;
using Labels = std::vector<ClientMetric::Label>;

constexpr double kRadPerSPerRpm = 2.0 * std::numbers::pi / 60.0;
constexpr double kMPerMm = 1e-3;
constexpr double kSPerUs = 1e-6;

class Families {
 public:
  MetricFamily& family(const std::string& name, const std::string& help, MetricType type) {
    families_.push_back({name, help, type, {}});
    return families_.back();
  }
  void gauge(const std::string& name, const std::string& help, double value) {
    add(family(name, help, MetricType::Gauge), {}, value);
  }
  void counter(const std::string& name, const std::string& help, double value) {
    add(family(name, help, MetricType::Counter), {}, value);
  }
  static void add(MetricFamily& f, Labels labels, double value) {
    ClientMetric m;
    m.label = std::move(labels);
    if (f.type == MetricType::Counter) {
      m.counter.value = value;
    } else {
      m.gauge.value = value;
    }
    f.metric.push_back(std::move(m));
  }
  std::vector<MetricFamily> all() const { return {families_.begin(), families_.end()}; }

 private:
  std::deque<MetricFamily> families_;  // a deque: the references family() returns stay valid
};

double num(const nlohmann::json& j, const char* key) {
  const auto at = j.find(key);
  return at != j.end() && at->is_number() ? at->get<double>() : 0.0;
}
double flag(const nlohmann::json& j, const char* key) { return j.value(key, false) ? 1.0 : 0.0; }

std::string hex_code(std::uint32_t code) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%04X", code);
  return text;
}

void setpoint_metrics(Families& f, const nlohmann::json& s) {
  f.gauge("afsd_feeder_enabled", "1 while the feeder is enabled", flag(s, "enabled"));
  auto& omega = f.family("afsd_screw_omega_radians_per_second",
                         "screw speed: asked by the operator, commanded after the clamps, measured", MetricType::Gauge);
  auto& u = f.family("afsd_traverse_speed_meters_per_second", "traverse speed U: asked, commanded, measured",
                     MetricType::Gauge);
  for (const auto& [kind, suffix] : {std::pair{"asked", "asked"}, {"commanded", "cmd"}, {"measured", "measured"}}) {
    Families::add(omega, {{"kind", kind}}, num(s, ("omega_" + std::string(suffix) + "_rpm").c_str()) * kRadPerSPerRpm);
    Families::add(u, {{"kind", kind}}, num(s, ("u_" + std::string(suffix) + "_mm_s").c_str()) * kMPerMm);
  }
  f.gauge("afsd_screw_omega_limit_radians_per_second", "the screw speed the clamps allow now",
          num(s, "omega_limit_rpm") * kRadPerSPerRpm);
  f.gauge("afsd_gap_meters", "gap between the funnel outlet and the base", num(s, "gap_mm") * kMPerMm);
  Families::add(f.family("afsd_clamp_reason", "1 for the reason the commanded screw speed differs from the asked",
                         MetricType::Gauge),
                {{"reason", s.value("clamp_reason", std::string("unknown"))}}, 1.0);
}

void prediction_metrics(Families& f, const nlohmann::json& p) {
  f.gauge("afsd_rf", "RF: the screw's theoretical delivery over the gap's theoretical take-away", num(p, "rf"));
  f.gauge("afsd_rf_crit", "RF_crit of the powder in use: above it the powder jams", num(p, "rf_crit"));
  f.gauge("afsd_jam_margin_ratio", "distance to the jam boundary as a fraction of it", num(p, "margin"));
  f.gauge("afsd_jam_predicted", "1 while the model predicts a jam", flag(p, "jam_predicted"));
  f.gauge("afsd_omega_jam_radians_per_second", "the jam boundary's screw speed at the present U and gap",
          num(p, "omega_jam_rpm") * kRadPerSPerRpm);
  f.gauge("afsd_omega_knee_radians_per_second", "the knee omega_c of the MFR curve at the present U and gap",
          num(p, "omega_knee_rpm") * kRadPerSPerRpm);
  f.gauge("afsd_mfr_grams_per_second", "the model's mass flow rate at the present point", num(p, "mfr_g_s"));
  f.gauge("afsd_deposited_grams", "mass deposited since the feeder was enabled", num(p, "deposited_g"));
  f.gauge("afsd_deposited_grams_per_meter", "mass deposited per length of track",
          num(p, "deposited_g_per_mm") / kMPerMm);
  f.gauge("afsd_travel_meters", "traverse travel since the feeder was enabled", num(p, "travel_mm") * kMPerMm);
  f.gauge("afsd_calibration_version", "the model version: 0 for the powder file, +1 per calibration",
          num(p, "model_version"));
  f.gauge("afsd_calibration_phi_gap", "phi_g in use", num(p, "phi_gap"));
  f.gauge("afsd_calibration_phi_screw_eta", "phi_s * eta_s in use", num(p, "phi_screw_eta"));
}

void health_metrics(Families& f, const nlohmann::json& h) {
  f.counter("afsd_loop_cycles_total", "control cycles run by the daemon since it started", num(h, "cycles"));
  f.counter("afsd_loop_overruns_total", "control cycles that ran past their period", num(h, "overruns"));
  f.gauge("afsd_loop_period_seconds", "the control loop's period", num(h, "period_us") * kSPerUs);
  auto& wake = f.family("afsd_loop_wake_latency_seconds",
                        "how late the loop woke after its deadline, over the last health window", MetricType::Gauge);
  for (const char* stat : {"min", "mean", "p99", "max"}) {
    Families::add(wake, {{"stat", stat}}, num(h, ("wake_latency_" + std::string(stat) + "_us").c_str()) * kSPerUs);
  }
  auto& compute = f.family("afsd_loop_compute_seconds", "time per phase of a cycle, over the last health window",
                           MetricType::Gauge);
  for (const char* phase : {"read", "update", "write"}) {
    for (const char* stat : {"mean", "max"}) {
      Families::add(compute, {{"phase", phase}, {"stat", stat}},
                    num(h, (std::string(phase) + "_" + stat + "_us").c_str()) * kSPerUs);
    }
  }
  f.counter("afsd_bus_pdo_length_errors_total", "PDOs of the wrong length dropped", num(h, "pdo_length_errors"));
  f.counter("afsd_bus_implausible_samples_total", "drive samples outside the plausibility limits",
            num(h, "implausible_samples"));
  f.counter("afsd_bus_emcy_junk_total", "EMCY frames dropped as junk", num(h, "emcy_junk"));
  f.counter("afsd_dds_dropped_samples_total", "telemetry samples the daemon's DDS bridge dropped",
            num(h, "dds_dropped_samples"));
  f.gauge("afsd_memory_locked", "1 when the daemon's memory is locked", flag(h, "memory_locked"));
}

void drive_metrics(Families& f, const nlohmann::json& drives) {
  auto& velocity =
      f.family("afsd_drive_velocity_radians_per_second", "measured motor speed of each drive", MetricType::Gauge);
  auto& target =
      f.family("afsd_drive_target_velocity_radians_per_second", "target motor speed of each drive", MetricType::Gauge);
  auto& torque =
      f.family("afsd_drive_torque_ratio", "torque of each drive as a fraction of its rated torque", MetricType::Gauge);
  auto& heartbeat = f.family("afsd_drive_heartbeat_ok", "1 while the drive's heartbeat is heard", MetricType::Gauge);
  auto& enabled =
      f.family("afsd_drive_operation_enabled", "1 while the drive is in Operation Enabled", MetricType::Gauge);
  auto& error = f.family("afsd_drive_error_code", "the drive's 0x603F error code, 0 for none", MetricType::Gauge);
  for (const auto& d : drives) {
    const Labels labels{{"node", std::to_string(d.value("node_id", 0))}, {"role", d.value("role", std::string())}};
    Families::add(velocity, labels, num(d, "velocity_rpm") * kRadPerSPerRpm);
    Families::add(target, labels, num(d, "velocity_target_rpm") * kRadPerSPerRpm);
    Families::add(torque, labels, num(d, "torque_percent") / 100.0);
    Families::add(heartbeat, labels, flag(d, "heartbeat_ok"));
    Families::add(enabled, labels, d.value("cia402_state", std::string()) == "operation_enabled" ? 1.0 : 0.0);
    Families::add(error, labels, num(d, "error_code"));
  }
}

}  // namespace

std::string prometheus_text(const RigSnapshot& snapshot) {
  Families f;
  const auto& state = snapshot.state;
  f.counter("afsd_web_dds_samples_total", "DDS samples afsd-web has received", static_cast<double>(snapshot.samples));
  if (state["setpoint_age_s"].is_number()) {
    f.gauge("afsd_web_setpoint_age_seconds", "time since the daemon's last setpoint sample",
            state["setpoint_age_s"].get<double>());
  }
  if (state["setpoint"].is_object()) setpoint_metrics(f, state["setpoint"]);
  if (state["prediction"].is_object()) prediction_metrics(f, state["prediction"]);
  if (state["loop_health"].is_object()) health_metrics(f, state["loop_health"]);
  if (!state["drives"].empty()) drive_metrics(f, state["drives"]);

  auto& active = f.family("afsd_alarms_active", "active alarms by code", MetricType::Gauge);
  for (const auto& [code, n] : snapshot.active_by_code) Families::add(active, {{"code", hex_code(code)}}, n);
  auto& raised = f.family("afsd_alarms_raised_total", "alarms raised since afsd-web started, by code and severity",
                          MetricType::Counter);
  for (const auto& [key, n] : snapshot.raised_by_code) {
    Families::add(raised, {{"code", hex_code(key.first)}, {"severity", key.second}}, static_cast<double>(n));
  }
  f.counter("afsd_dem_points_total", "DEM results received since afsd-web started",
            static_cast<double>(snapshot.dem_points));
  f.counter("afsd_dem_points_jammed_total", "DEM results with a jam verdict received since afsd-web started",
            static_cast<double>(snapshot.dem_points_jammed));

  std::ostringstream out;
  prometheus::TextSerializer().Serialize(out, f.all());
  return out.str();
}

}  // namespace afsd::web
