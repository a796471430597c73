// afsd-monitor: subscribes to every afsd topic and shows the rig on one screen, refreshed in place,
// or (--json) writes one JSON object per received sample per line for scripts.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <deque>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "daemon/recorder/event_log.hpp"
#include "daemon/recorder/time_text.hpp"
#include "dds/samples.hpp"
#include "tools/dds_cli.hpp"
#include "tools/monitor_json.hpp"
#include "tools/rig_readers.hpp"

namespace afsd {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

constexpr std::size_t kAlarmsShown = 5;

// What the screen shows: the newest sample of each topic.
struct RigView {
  std::optional<msg::FeederSetpoint> setpoint;
  std::optional<msg::FeederPrediction> prediction;
  std::optional<msg::LoopHealth> health;
  std::optional<msg::FeederConfiguration> configuration;
  std::optional<msg::DemResult> dem;
  std::optional<msg::CommandReply> reply;
  std::map<unsigned, msg::DriveState> drives;
  std::map<unsigned, msg::DriveIdentity> identities;
  std::deque<msg::Alarm> alarms;
  std::uint64_t samples = 0;

  // --once is complete when the daemon's steady topics have all been seen.
  bool complete() const { return setpoint && prediction && health && !drives.empty(); }
};

template <typename PlainEnum, typename IdlEnum>
const char* name(IdlEnum v) {
  const auto raw = static_cast<std::uint32_t>(v);
  return raw > 255U ? "unknown" : dds::to_string(static_cast<PlainEnum>(raw));
}

std::string clock_text(std::uint64_t unix_ns) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ns / 1000000000ULL);
  std::tm local{};
  localtime_r(&seconds, &local);
  char text[16];
  std::strftime(text, sizeof text, "%H:%M:%S", &local);
  return text;
}

// A printf-style function rather than a template, so the compiler checks each format against its
// arguments (and Debian's -Werror=format-security accepts the calls without arguments).
[[gnu::format(printf, 2, 3)]] void line(std::string& out, const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list sizing;
  va_copy(sizing, args);
  // Sized first, so long alarm messages and paths are never cut.
  const int size = std::vsnprintf(nullptr, 0, format, sizing);
  va_end(sizing);
  if (size > 0) {
    const std::size_t at = out.size();
    out.resize(at + static_cast<std::size_t>(size) + 1);
    std::vsnprintf(out.data() + at, static_cast<std::size_t>(size) + 1, format, args);
    out.back() = '\n';
  }
  va_end(args);
}

// A coefficient in use and where it comes from: "0.266 +- 0.004 (fitted, 12 points)" or
// "0.550 (powder file)".
std::string coefficient_text(double value, bool fitted, std::uint32_t points, double std_error) {
  char text[80];
  if (fitted) {
    std::snprintf(text, sizeof text, "%.4g +- %.2g (fitted, %u points)", value, std_error, points);
  } else {
    std::snprintf(text, sizeof text, "%.4g (powder file)", value);
  }
  return text;
}

// RF_crit fitted from the DEM's verdicts, or "none" before there are jammed and free points.
std::string rf_crit_dem_text(double rf_crit_dem) {
  if (!std::isfinite(rf_crit_dem)) return "none";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", rf_crit_dem);
  return text;
}

std::string render(const RigView& v, long domain_id) {
  std::string out;
  line(out, "afsd-monitor   domain %ld   %s   samples %llu", domain_id, clock_text(dds::now_unix_ns()).c_str(),
       static_cast<unsigned long long>(v.samples));
  if (const auto& s = v.setpoint) {
    line(out, "FEEDER  %-9s  %-8s  target %-5s  clamp %s", name<dds::Lifecycle>(s->lifecycle()),
         s->enabled() ? "enabled" : "disabled", name<dds::TargetMode>(s->target_mode()),
         name<dds::ClampReason>(s->clamp_reason()));
    line(out, "  omega  asked %8.1f rpm   cmd %8.1f rpm   measured %8.1f rpm", s->omega_asked_rpm(), s->omega_cmd_rpm(),
         s->omega_measured_rpm());
    line(out, "  U      asked %8.2f mm/s  cmd %8.2f mm/s  measured %8.2f mm/s   gap %.2f mm", s->u_asked_mm_s(),
         s->u_cmd_mm_s(), s->u_measured_mm_s(), s->gap_mm());
    if (s->target_mode() == msg::TARGET_MFR) line(out, "  MFR target %.3f g/s", s->mfr_target_g_s());
  } else {
    line(out, "FEEDER  (no setpoint yet)");
  }
  if (const auto& p = v.prediction) {
    line(out, "MODEL   powder %s   RF %.2f / RF_crit %.2f   margin %.2f%s", p->powder_name().c_str(), p->rf(),
         p->rf_crit(), p->margin(), p->jam_predicted() ? "   JAM PREDICTED" : "");
    line(out, "  omega_jam %.1f rpm   omega_c %.1f rpm   MFR %.3f g/s   NMFR %.2f mm/s   model v%u", p->omega_jam_rpm(),
         p->omega_knee_rpm(), p->mfr_g_s(), p->nmfr_mm_s(), p->model_version());
    line(out, "  deposited %.4f g/mm   (%.2f g over %.1f mm)", p->deposited_g_per_mm(), p->deposited_g(),
         p->travel_mm());
    line(out, "  phi_gap %s   phi_screw_eta %s   RF_crit(DEM) %s",
         coefficient_text(p->phi_gap(), p->phi_gap_fitted(), p->phi_gap_points(), p->phi_gap_std_error()).c_str(),
         coefficient_text(p->phi_screw_eta(), p->phi_screw_eta_fitted(), p->phi_screw_eta_points(),
                          p->phi_screw_eta_std_error())
             .c_str(),
         rf_crit_dem_text(p->rf_crit_dem()).c_str());
  } else {
    line(out, "MODEL   (no prediction yet)");
  }
  line(out, "DRIVES");
  if (v.drives.empty()) line(out, "  (no drive state yet)");
  for (const auto& [node, d] : v.drives) {
    line(out, "  node %3u %-8s %-22s sw 0x%04x  %8.1f rpm (target %8.1f)  torque %6.1f %%  hb %s  %s%s", node,
         name<dds::DriveRole>(d.role()), name<dds::Cia402State>(d.cia402_state()), d.statusword(), d.velocity_rpm(),
         d.velocity_target_rpm(), d.torque_percent(), d.heartbeat_ok() ? "ok" : "LOST",
         d.error_code() != 0 ? "error " : "", d.alarm_name().c_str());
  }
  for (const auto& [node, i] : v.identities) {
    line(out, "  node %3u %-8s vendor 0x%08X  product 0x%08X  revision 0x%08X  serial %u  '%s'", node,
         name<dds::DriveRole>(i.role()), i.vendor_id(), i.product_code(), i.revision(), i.serial_number(),
         i.device_name().c_str());
  }
  if (const auto& h = v.health) {
    line(out, "LOOP    period %.0f us   wake latency min/mean/p99/max %.1f/%.1f/%.1f/%.1f us", h->period_us(),
         h->wake_latency_min_us(), h->wake_latency_mean_us(), h->wake_latency_p99_us(), h->wake_latency_max_us());
    line(out, "  compute mean/max: read %.1f/%.1f  update %.1f/%.1f  write %.1f/%.1f us", h->read_mean_us(),
         h->read_max_us(), h->update_mean_us(), h->update_max_us(), h->write_mean_us(), h->write_max_us());
    line(out, "  overruns %llu of %llu cycles   bus %s   %s prio %d%s   dds dropped %llu",
         static_cast<unsigned long long>(h->overruns()), static_cast<unsigned long long>(h->cycles()),
         name<dds::BusState>(h->bus_state()), h->sched_policy().c_str(), h->sched_priority(),
         h->memory_locked() ? "" : " (memory not locked)", static_cast<unsigned long long>(h->dds_dropped_samples()));
    if (h->error_counters_known()) {
      line(out, "  CAN error counters: TEC %u  REC %u   bus-off restarts by the daemon %llu", h->tx_error_count(),
           h->rx_error_count(), static_cast<unsigned long long>(h->bus_off_restarts()));
    } else {
      line(out, "  CAN error counters: not reported   bus-off restarts by the daemon %llu",
           static_cast<unsigned long long>(h->bus_off_restarts()));
    }
    line(out, "  bus junk dropped: %llu PDOs of wrong length, %llu implausible samples, %llu EMCYs",
         static_cast<unsigned long long>(h->pdo_length_errors()),
         static_cast<unsigned long long>(h->implausible_samples()), static_cast<unsigned long long>(h->emcy_junk()));
  } else {
    line(out, "LOOP    (no health yet)");
  }
  line(out, "ALARMS (newest last)");
  if (v.alarms.empty()) line(out, "  (none)");
  for (const auto& a : v.alarms) {
    line(out, "  %s %-8s %-6u %-10s %s%s%s%s", clock_text(a.time_unix_ns()).c_str(),
         name<dds::AlarmSeverity>(a.severity()), a.code(), a.source().c_str(), a.field().c_str(),
         a.field().size() > 0 ? ": " : "", a.message().c_str(), a.active() ? "" : " (cleared)");
  }
  if (const auto& r = v.reply) {
    line(out, "LAST REPLY  command %llu from %s: %s %s", static_cast<unsigned long long>(r->command_id()),
         r->sender().c_str(), r->accepted() ? "accepted" : "rejected", r->reason().c_str());
  }
  if (const auto& dem = v.dem) {
    line(out, "DEM     case %llu  U %.1f mm/s  omega %.1f rpm  gap %.2f mm: MFR %.3f g/s  phi_I %.3f  %s",
         static_cast<unsigned long long>(dem->case_id()), dem->u_mm_s(), dem->omega_rpm(), dem->gap_mm(),
         dem->mfr_g_s(), dem->phi_cell1_mean(), dem->jammed() ? "JAMMED" : "free");
  }
  if (const auto& c = v.configuration) {
    line(out, "CONFIG  %s   powder %s   loop %.0f Hz   telemetry %.0f Hz   can %s", c->config_file().c_str(),
         c->powder_name().c_str(), c->loop_rate_hz(), c->telemetry_rate_hz(), c->can_interface().c_str());
  }
  return out;
}

// One event of the event log as a line for a person.
std::string event_text(const nlohmann::json& e) {
  const std::string kind = e.value("kind", "");
  auto text = [&](const char* key) { return e.contains(key) && e[key].is_string() ? e[key].get<std::string>() : ""; };
  char line[512];
  if (kind == "alarm") {
    std::snprintf(line, sizeof line, "alarm 0x%04X %s [%s] %s%s", e.value("code", 0u), text("severity").c_str(),
                  text("source").c_str(), text("message").c_str(), e.value("active", true) ? "" : " (inactive)");
  } else if (kind == "command") {
    const bool accepted = e.value("accepted", false);
    std::snprintf(line, sizeof line, "command %s from '%s' (DDS writer %s) %s%s%s%s", text("command").c_str(),
                  text("sender").c_str(), text("sender_guid").c_str(), accepted ? "accepted" : "rejected",
                  accepted ? "" : ": ", text("field").c_str(), accepted ? "" : (": " + text("reason")).c_str());
  } else if (kind == "lifecycle") {
    std::snprintf(line, sizeof line, "lifecycle %s -> %s%s%s", text("from").c_str(), text("to").c_str(),
                  e.contains("reason") ? ": " : "", text("reason").c_str());
  } else if (kind == "daemon") {
    nlohmann::json rest = e;
    for (const char* k : {"kind", "event", "time", "time_unix_ns", "seq"}) rest.erase(k);
    std::snprintf(line, sizeof line, "daemon %s %s", text("event").c_str(), rest.empty() ? "" : rest.dump().c_str());
  } else {
    nlohmann::json rest = e;
    for (const char* k : {"kind", "time", "time_unix_ns", "seq"}) rest.erase(k);
    std::snprintf(line, sizeof line, "%s %s", kind.c_str(), rest.dump().c_str());
  }
  return text("time") + "  " + line;
}

// afsd-monitor --events: the event log, from files (no DDS).
int show_events(const std::string& config_file, const std::string& state_dir_option, const std::string& since,
                bool json) {
  namespace fs = std::filesystem;
  fs::path state_dir = state_dir_option;
  std::int64_t since_ns = 0;
  try {
    if (state_dir.empty()) state_dir = config::state_dir(config::load_feeder_config(config_file).recorder);
  } catch (const std::exception& e) {
    std::cerr << "afsd-monitor: " << e.what() << '\n';
    return 2;
  }
  if (!since.empty()) {
    const auto parsed = recorder::parse_since(since, recorder::realtime_ns());
    if (!parsed) {
      std::cerr << "afsd-monitor: --since '" << since
                << "': expected an ISO 8601 UTC time (2026-12-16T18:40:00Z, or a date), an age (90s, 15m, 2h, 1d) "
                   "or @unix_seconds\n";
      return 2;
    }
    since_ns = *parsed;
  }
  if (recorder::event_log_files(state_dir).empty()) {
    std::cerr << "afsd-monitor: no event log in " << state_dir.string() << '\n';
    return 1;
  }
  std::size_t skipped = 0;
  for (const auto& e : recorder::read_events(state_dir, since_ns, &skipped)) {
    std::cout << (json ? e.dump() : event_text(e)) << '\n';
  }
  if (skipped > 0) std::cerr << "afsd-monitor: " << skipped << " line(s) of the event log are not JSON; skipped\n";
  return 0;
}

}  // namespace

// Inside namespace afsd so that dds:: means afsd::dds, not Fast DDS's global ::dds.
int run(int argc, char** argv) {
  CLI::App app{"afsd-monitor: live view of the afsd-feeder daemon over DDS"};
  tools::DdsCliOptions dds_options;
  tools::add_dds_options(app, dds_options);
  bool json = false;
  bool once = false;
  double duration_s = 0.0;
  double refresh_hz = 4.0;
  app.add_flag("--json", json, "one JSON object per sample per line: \"topic\" plus the IDL fields");
  app.add_flag("--once", once, "print one snapshot (with --json: the newest sample of each topic) and exit");
  app.add_option("--duration-s", duration_s,
                 "stop after this many seconds (0 = until Ctrl-C; with --once: the longest wait, default 5)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--refresh-hz", refresh_hz, "screen refresh rate")
      ->check(CLI::Range(0.1, 50.0))
      ->capture_default_str();
  bool events = false;
  std::string since;
  std::string state_dir;
  app.add_flag("--events", events,
               "print the daemon's event log (alarms, commands, lifecycle, calibrations) from the state directory "
               "and exit; --json: as stored, one object per line");
  app.add_option("--since", since,
                 "with --events: from this time on: ISO 8601 UTC (2026-12-16T18:40:00Z, or a date), an age (90s, "
                 "15m, 2h, 1d) or @unix_seconds");
  app.add_option("--state-dir", state_dir,
                 "with --events: the state directory (default: recorder.state_dir of --config)");
  CLI11_PARSE(app, argc, argv);
  if ((!since.empty() || !state_dir.empty()) && !events) {
    std::cerr << "afsd-monitor: --since and --state-dir go with --events\n";
    return 2;
  }
  if (events) return show_events(dds_options.config_file, state_dir, since, json);
  if (once && duration_s == 0.0) duration_s = 5.0;

  tools::DdsTarget target;
  try {
    target = tools::resolve_dds_target(dds_options);
  } catch (const std::exception& e) {
    std::cerr << "afsd-monitor: " << e.what() << '\n';
    return 2;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  std::mutex mutex;  // guards view and stdout
  RigView view;
  // Streaming JSON prints on arrival; everything else updates the view.
  const bool stream_json = json && !once;
  auto emit = [&](const char* topic, nlohmann::json j) {
    j["topic"] = topic;
    std::cout << j.dump() << '\n' << std::flush;
  };
  auto keep = [&](const char* topic, auto& slot, const auto& sample) {
    std::lock_guard<std::mutex> lock(mutex);
    ++view.samples;
    if (stream_json) emit(topic, tools::to_json(sample));
    slot = sample;
  };

  tools::RigCallbacks callbacks;
  callbacks.drive_state = [&](const msg::DriveState& s) {
    std::lock_guard<std::mutex> lock(mutex);
    ++view.samples;
    if (stream_json) emit("drive_state", tools::to_json(s));
    view.drives[s.node_id()] = s;
  };
  callbacks.drive_identity = [&](const msg::DriveIdentity& s) {
    std::lock_guard<std::mutex> lock(mutex);
    ++view.samples;
    if (stream_json) emit("drive_identity", tools::to_json(s));
    view.identities[s.node_id()] = s;
  };
  callbacks.setpoint = [&](const msg::FeederSetpoint& s) { keep("setpoint", view.setpoint, s); };
  callbacks.prediction = [&](const msg::FeederPrediction& s) { keep("prediction", view.prediction, s); };
  callbacks.dem_result = [&](const msg::DemResult& s) { keep("dem_result", view.dem, s); };
  callbacks.loop_health = [&](const msg::LoopHealth& s) { keep("loop_health", view.health, s); };
  callbacks.configuration = [&](const msg::FeederConfiguration& s) { keep("configuration", view.configuration, s); };
  callbacks.command_reply = [&](const msg::CommandReply& s) { keep("command_reply", view.reply, s); };
  callbacks.alarm = [&](const msg::Alarm& s) {
    std::lock_guard<std::mutex> lock(mutex);
    ++view.samples;
    if (stream_json) emit("alarm", tools::to_json(s));
    view.alarms.push_back(s);
    if (view.alarms.size() > kAlarmsShown) view.alarms.pop_front();
  };
  callbacks.command = [&](const msg::FeederCommand& s) {
    std::lock_guard<std::mutex> lock(mutex);
    ++view.samples;
    if (stream_json) emit("command", tools::to_json(s));
  };

  try {
    const tools::RigReaders readers(target.domain_id, target.profile_file, "afsd-monitor", target.naming, callbacks,
                                    [](const std::string& why) { std::cerr << "afsd-monitor: " << why << '\n'; });
    if (readers.readers() == 0) {
      std::cerr << "afsd-monitor: no topic could be subscribed\n";
      return 2;
    }

    const bool terminal = ::isatty(STDOUT_FILENO) != 0;
    const auto start = std::chrono::steady_clock::now();
    const auto refresh = std::chrono::duration<double>(1.0 / refresh_hz);
    auto next_frame = start;
    bool snapshot_ready = false;
    while (!g_stop) {
      const auto now = std::chrono::steady_clock::now();
      const bool expired = duration_s > 0.0 && now - start >= std::chrono::duration<double>(duration_s);
      {
        std::lock_guard<std::mutex> lock(mutex);
        snapshot_ready = view.complete();
        if (once && (snapshot_ready || expired)) break;
        if (!json && !once && now >= next_frame) {
          // Home the cursor and clear below it: the screen refreshes in place, without flicker.
          std::cout << (terminal ? "\x1b[H\x1b[J" : "\n") << render(view, target.domain_id) << std::flush;
          next_frame += std::chrono::duration_cast<std::chrono::steady_clock::duration>(refresh);
        }
      }
      if (expired) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }

    std::lock_guard<std::mutex> lock(mutex);
    if (once) {
      if (json) {
        for (const auto& [node, d] : view.drives) emit("drive_state", tools::to_json(d));
        for (const auto& [node, i] : view.identities) emit("drive_identity", tools::to_json(i));
        if (view.setpoint) emit("setpoint", tools::to_json(*view.setpoint));
        if (view.prediction) emit("prediction", tools::to_json(*view.prediction));
        if (view.health) emit("loop_health", tools::to_json(*view.health));
        if (view.configuration) emit("configuration", tools::to_json(*view.configuration));
        if (view.dem) emit("dem_result", tools::to_json(*view.dem));
        for (const auto& a : view.alarms) emit("alarm", tools::to_json(a));
      } else {
        std::cout << render(view, target.domain_id) << std::flush;
      }
      if (view.samples == 0) {
        std::cerr << "afsd-monitor: no samples on domain " << target.domain_id << " (is afsd-feederd running?)\n";
        return 1;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "afsd-monitor: " << e.what() << '\n';
    return 2;
  }
  return 0;
}

}  // namespace afsd

int main(int argc, char** argv) { return afsd::run(argc, argv); }
