// afsd-feederd: the feeder daemon. Wires the configuration, the CAN bus (SocketCAN, or the embedded
// simulated drives on an in-process bus), the CANopen master, the DDS bridge, the real-time loop
// (daemon/feeder_loop.cpp) and systemd. The main thread owns signals (SIGTERM/SIGINT stop in
// sequence, SIGHUP reloads), logging (the journal under systemd, else stderr) and the systemd
// notifications; it never touches the loop's state except through the loop's wait-free hand-offs.
// --check validates the config and the files it names and exits (docs/install.md).
#include <fastrtps/config.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#include "config/feeder_config.hpp"
#include "config/measured_points.hpp"
#include "daemon/can_watch.hpp"
#include "daemon/dds/dds_bridge.hpp"
#include "daemon/dem/dem_service.hpp"
#include "daemon/feeder_loop.hpp"
#include "daemon/loop_parameters.hpp"
#include "daemon/recorder/event_log.hpp"
#include "daemon/recorder/flight_recorder.hpp"
#include "daemon/rt/realtime_setup.hpp"
#include "daemon/systemd/journal.hpp"
#include "daemon/systemd/notifier.hpp"
#include "drivers/can/can_link.hpp"
#include "drivers/can/in_process_bus.hpp"
#include "drivers/can/socketcan_bus.hpp"
#include "drivers/from_config.hpp"
#include "drivers/sim/sim_control.hpp"
#include "drivers/sim/sim_rig.hpp"
#include "models/yaml/yaml_reader.hpp"

namespace {

using afsd::daemon::Lifecycle;

// The simulated rig of `can.interface: sim`: both drives on an in-process bus, stepped by a thread
// of their own, and the same fault-command socket afsd-sim-drive offers.
struct EmbeddedSimulation {
  afsd::can::InProcessBus bus;
  std::unique_ptr<afsd::can::CanBus> screw_bus = bus.open();
  std::unique_ptr<afsd::can::CanBus> traverse_bus = bus.open();
  std::unique_ptr<afsd::can::CanBus> master_bus = bus.open();
  afsd::feeder::FeederModel model;
  afsd::sim::SimRig rig;
  std::unique_ptr<afsd::sim::ControlSocket> control;
  afsd::sim::SimRigThread thread;

  explicit EmbeddedSimulation(const afsd::config::FeederConfig& config)
      : model(config.model()),
        rig(*screw_bus, *traverse_bus, afsd::drivers::rig_config(config), model),
        control(config.simulation.control_socket.empty()
                    ? nullptr
                    : std::make_unique<afsd::sim::ControlSocket>(config.simulation.control_socket)),
        // Just below the loop: the simulated drives keep their timing as real ones would.
        thread(rig, std::chrono::milliseconds(1), std::max(1, static_cast<int>(config.control.rt_priority) - 1)) {}
};

std::string loop_status_line(const afsd::daemon::LoopStatus& s) {
  char line[256];
  if (s.lifecycle != Lifecycle::kRunning) {
    std::snprintf(line, sizeof line, "%s%s%s", afsd::daemon::to_string(s.lifecycle), s.failure.data[0] ? ": " : "",
                  s.failure.data);
    return line;
  }
  std::snprintf(line, sizeof line,
                "%s, powder %s gap %.2f mm, omega %.1f rpm (cmd %.1f, %s), U %.1f mm/s, RF %.2f / %.1f, jams %llu, "
                "overruns %llu",
                s.enabled ? "feeding" : "idle", s.powder_name.data, s.gap_mm, s.omega_rpm, s.omega_cmd_rpm,
                afsd::control::to_string(s.clamp_reason), s.u_mm_s, s.rf, s.rf_crit,
                static_cast<unsigned long long>(s.jams), static_cast<unsigned long long>(s.overruns));
  return line;
}

// The loop's line, then the DEM thread's activity when there is one: `systemctl status` shows whether
// a point is being simulated, and a test waits for it instead of reading the log.
std::string status_line(const afsd::daemon::LoopStatus& s, const afsd::daemon::DemService* dem) {
  std::string line = loop_status_line(s);
  if (dem == nullptr) return line;
  const afsd::daemon::DemActivity activity = dem->activity();
  return line + "; DEM " + (activity.running ? "running" : "idle") + ", " + std::to_string(activity.points_begun) +
         " points begun";
}

// A reload may change the model, the limits and the jam settings; what the bus and the loop were
// built from needs a restart.
std::optional<std::string> restart_only_change(const afsd::config::FeederConfig& now,
                                               const afsd::config::FeederConfig& next) {
  if (now.can.interface != next.can.interface) return "can.interface";
  if (now.screw_drive.node_id != next.screw_drive.node_id) return "drives.screw.node_id";
  if (now.traverse_drive.node_id != next.traverse_drive.node_id) return "drives.traverse.node_id";
  if (now.control.loop_rate_hz != next.control.loop_rate_hz) return "control.loop_rate_hz";
  if (now.dds.domain_id != next.dds.domain_id) return "dds.domain_id";
  if (now.canopen.sync_period_us != next.canopen.sync_period_us) return "canopen.sync_period_us";
  // The drives got these at boot (0x1016, the master's heartbeat).
  if (now.canopen.master_node_id != next.canopen.master_node_id) return "canopen.master_node_id";
  if (now.canopen.master_heartbeat_period_ms != next.canopen.master_heartbeat_period_ms) {
    return "canopen.master_heartbeat_period_ms";
  }
  if (now.canopen.screw_consumer_timeout_ms != next.canopen.screw_consumer_timeout_ms) {
    return "canopen.screw_consumer_timeout_ms";
  }
  if (now.canopen.traverse_consumer_timeout_ms != next.canopen.traverse_consumer_timeout_ms) {
    return "canopen.traverse_consumer_timeout_ms";
  }
  if (now.recorder != next.recorder) return "recorder";  // its rings and files were set up at start
  return std::nullopt;
}

// FNV-1a 64 of the config file as it was loaded: which config a recording was made with.
std::string config_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t h = 14695981039346656037ull;
  for (char c; in.get(c);) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return text;
}

// The event log's word on the run before this one: in the log, and as an alarm the loop raises in
// its first cycle (warning when it did not stop cleanly).
void report_previous_run(const afsd::recorder::PreviousRun& previous, afsd::daemon::FeederLoop& loop) {
  if (!previous.found) {
    spdlog::info("event log: no previous run recorded");
    return;
  }
  std::string last = previous.last_events.empty() ? std::string("none") : previous.last_events.back().dump();
  for (const auto& e : previous.last_events) spdlog::info("previous run: {}", e.dump());
  if (previous.clean) {
    spdlog::info("the previous run ended cleanly");
    loop.raise_at_start(afsd::dds::AlarmSeverity::kInfo, afsd::daemon::alarm_code::kPreviousRunClean,
                        "the previous run ended cleanly");
  } else {
    spdlog::warn("the previous run did NOT end cleanly (killed, crashed or power lost); its last event: {}", last);
    loop.raise_at_start(afsd::dds::AlarmSeverity::kWarning, afsd::daemon::alarm_code::kPreviousRunUnclean,
                        "the previous run did not end cleanly; its last event: " + last);
  }
}

void drain_logs(afsd::daemon::FeederLoop& loop, const afsd::systemd::AlarmNodes& nodes) {
  afsd::daemon::LogEvent e;
  while (loop.pop_log(e)) afsd::systemd::write_log_event(e, nodes);
}

// Everything the daemon validates before any thread starts (a ConfigError: exit 2); --check stops here.
struct ValidatedConfig {
  afsd::config::FeederConfig config;
  afsd::daemon::LoopParameters parameters;
  std::vector<afsd::config::MeasuredPoint> measured_points;
};

ValidatedConfig load_validated(const std::string& config_path) {
  afsd::config::FeederConfig config = afsd::config::load_feeder_config(config_path);
  afsd::daemon::LoopParameters parameters = afsd::daemon::make_loop_parameters(config, 1);
  std::vector<afsd::config::MeasuredPoint> measured_points;
  if (config.dem.mode != afsd::config::DemMode::kOff && !config.dem.measured_points_file.empty()) {
    measured_points =
        afsd::config::load_measured_points(config.dem.measured_points_file, config.powder.physics.particle_size_mm);
  }
  return {std::move(config), parameters, std::move(measured_points)};
}

int run(const std::string& config_path, double duration_s) {
  ValidatedConfig validated = load_validated(config_path);
  afsd::config::FeederConfig config = std::move(validated.config);
  std::uint32_t version = 1;
  const afsd::daemon::LoopParameters& parameters = validated.parameters;
  std::vector<afsd::config::MeasuredPoint> measured_points = std::move(validated.measured_points);
  spdlog::info("config {} loaded: powder {}, gap {} mm, CAN {}, loop {} Hz", config_path, config.powder.name,
               config.gap_mm, config.can.interface, config.control.loop_rate_hz);
  const afsd::systemd::AlarmNodes nodes{static_cast<std::uint8_t>(config.screw_drive.node_id),
                                        static_cast<std::uint8_t>(config.traverse_drive.node_id)};

  // Before any thread starts: with memory locked (the loop's mlockall), only a block with a mapping
  // of its own gives its pages back when freed (the DEM thread's engines, built at every point).
  if (!afsd::rt::map_large_blocks_apart()) spdlog::warn("mallopt(M_MMAP_THRESHOLD) refused: freed DEM memory stays");
  // And every thread's stack small, since the lock makes all of it resident (rt::kThreadStackBytes).
  if (!afsd::rt::set_default_thread_stack()) {
    spdlog::warn("pthread_setattr_default_np refused: each thread locks a stack of RLIMIT_STACK");
  }

  // Signals go to the main thread only: block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  // The event log first: it says how the previous run ended before this one adds to it.
  const std::filesystem::path state_dir = std::filesystem::absolute(afsd::config::state_dir(config.recorder));
  const afsd::recorder::PreviousRun previous = afsd::recorder::read_previous_run(state_dir, 5);
  afsd::recorder::EventLog events({state_dir, config.recorder.event_fsync_interval_ms,
                                   static_cast<std::uint64_t>(config.recorder.event_log_rotate_mb) << 20,
                                   static_cast<std::size_t>(config.recorder.event_log_files)});
  const std::string hash = config_hash(config_path);
  events.append("daemon", {{"event", "started"},
                           {"pid", ::getpid()},
                           {"version", AFSD_VERSION},
                           {"config_file", config_path},
                           {"config_hash", hash},
                           {"previous_run_clean", previous.found ? nlohmann::json(previous.clean) : nlohmann::json()}});
  spdlog::info("event log {}; recordings in {}", events.path().string(), (state_dir / "recordings").string());

  afsd::dds::DdsBridge bridge(config.dds);
  bridge.publish_configuration(afsd::dds::make_configuration_sample(config));

  std::unique_ptr<EmbeddedSimulation> simulation;
  std::unique_ptr<afsd::can::CanBus> socketcan;
  afsd::can::CanBus* bus = nullptr;
  afsd::can::CanLink link;
  if (config.can.interface == "sim") {
    simulation = std::make_unique<EmbeddedSimulation>(config);
    bus = simulation->master_bus.get();
    spdlog::info("simulated drives on an in-process bus (can.interface: sim)");
  } else {
    socketcan = std::make_unique<afsd::can::SocketCanBus>(afsd::drivers::socketcan_options(config));
    bus = socketcan.get();
    // A controller at another bit rate than the drives' P3-01 sees only error frames: refuse before
    // booting them. vcan has no bit timing: nothing to compare.
    link = afsd::can::read_can_link(config.can.interface);
    if (const std::string mismatch = afsd::can::bitrate_mismatch(link, config.can.interface, config.can.bitrate_kbit_s);
        !mismatch.empty()) {
      spdlog::error("{}; the drives are not booted", mismatch);
      return 1;
    }
    if (link.bitrate_bit_s) {
      spdlog::info("{}: {} bit/s as can.bitrate_kbit_s, controller {}", config.can.interface, *link.bitrate_bit_s,
                   link.state ? afsd::can::can_state_text(*link.state) : "state unknown");
    } else {
      spdlog::info("{}: a {} interface without bit timing: can.bitrate_kbit_s ({}) not checked", config.can.interface,
                   link.kind.empty() ? "non-CAN" : link.kind, config.can.bitrate_kbit_s);
    }
  }

  afsd::canopen::Master master(*bus, afsd::drivers::master_config(config));
  afsd::daemon::LoopOptions options;
  options.loop_rate_hz = config.control.loop_rate_hz;
  options.rt_priority = static_cast<int>(config.control.rt_priority);
  options.simulated_bus = simulation != nullptr;
  afsd::recorder::FlightRecorderSettings recording;
  recording.state_dir = state_dir;
  recording.window_s = config.recorder.window_s;
  recording.max_recordings = static_cast<std::size_t>(config.recorder.max_recordings);
  recording.max_total_bytes = static_cast<std::uint64_t>(config.recorder.max_recordings_mb) << 20;
  recording.loop_rate_hz = config.control.loop_rate_hz;
  recording.sync_rate_hz = 1e6 / static_cast<double>(config.canopen.sync_period_us);
  recording.interface = config.can.interface;
  recording.header = {{"config_file", config_path},
                      {"config_hash", hash},
                      {"versions", {{"afsd_feeder", AFSD_VERSION}, {"fastdds", FASTRTPS_VERSION_STR}}},
                      {"screw_node_id", config.screw_drive.node_id},
                      {"traverse_node_id", config.traverse_drive.node_id},
                      {"master_node_id", config.canopen.master_node_id},
                      {"loop_rate_hz", config.control.loop_rate_hz},
                      {"sync_period_us", config.canopen.sync_period_us}};
  recording.on_written = [&events](const std::filesystem::path& dir, const std::string& causes) {
    events.append("recording", {{"path", dir.string()}, {"causes", causes}});
  };
  afsd::recorder::FlightRecorder flight(std::move(recording));

  options.implausible_in_a_row_max = config.plausibility.implausible_in_a_row_max;
  afsd::daemon::FeederLoop loop(master, bridge, afsd::drivers::screw_profile(config),
                                static_cast<afsd::canopen::NodeId>(config.screw_drive.node_id),
                                afsd::drivers::traverse_profile(config),
                                static_cast<afsd::canopen::NodeId>(config.traverse_drive.node_id), parameters, options);
  loop.attach_recorders(&flight, &events);
  report_previous_run(previous, loop);
  std::unique_ptr<afsd::daemon::CanWatch> can_watch;
  if (socketcan) can_watch = std::make_unique<afsd::daemon::CanWatch>(config.can.interface, link, loop, events);

  std::atomic<bool> stop_requested{false};
  std::thread loop_thread([&] { loop.run(stop_requested); });
  // The DEM twin at the lowest priority; it talks to the loop through wait-free hand-offs only.
  std::unique_ptr<afsd::daemon::DemService> dem;
  if (config.dem.mode != afsd::config::DemMode::kOff) {
    dem = std::make_unique<afsd::daemon::DemService>(config, std::move(measured_points), loop, bridge);
  } else {
    spdlog::info("dem.mode off: no DEM thread; the loop runs on the model alone");
  }

  afsd::systemd::Notifier notifier;
  std::unique_ptr<afsd::systemd::WatchdogSupervisor> watchdog;
  const auto watchdog_interval = afsd::systemd::Notifier::watchdog_interval();
  if (watchdog_interval.count() > 0) {
    watchdog = std::make_unique<afsd::systemd::WatchdogSupervisor>(
        notifier, loop.heartbeat(), [&loop, &dem] { return status_line(loop.status(), dem.get()); },
        watchdog_interval / 2);
  }

  const auto started = std::chrono::steady_clock::now();
  bool ready_sent = false;
  bool stopping = false;
  afsd::daemon::DemActivity dem_activity;
  for (;;) {
    const timespec wait{0, 50'000'000};
    const int signal = sigtimedwait(&signals, nullptr, &wait);
    drain_logs(loop, nodes);
    if (simulation && simulation->control) simulation->control->serve(simulation->rig);
    const afsd::daemon::LoopStatus status = loop.status();
    if (status.lifecycle == Lifecycle::kStopped || status.lifecycle == Lifecycle::kFailed) break;
    if (can_watch) can_watch->poll(std::chrono::steady_clock::now(), status.bus_state, config.can.bus_off_restart_ms);
    if (!ready_sent && loop.ready()) {
      notifier.ready(status_line(status, dem.get()));
      ready_sent = true;
      spdlog::info("ready: {}", status_line(status, dem.get()));
    }
    // A point begun or ended shows at once, not only at the next watchdog check.
    if (dem && ready_sent && dem->activity() != dem_activity) {
      dem_activity = dem->activity();  // a change between the two reads shows at the next turn
      notifier.status(status_line(status, dem.get()));
    }
    const bool duration_over =
        duration_s > 0.0 && std::chrono::steady_clock::now() - started > std::chrono::duration<double>(duration_s);
    if ((signal == SIGTERM || signal == SIGINT || duration_over) && !stopping) {
      stopping = true;
      notifier.stopping();
      spdlog::info("{}: stopping in sequence (omega, then U, then the drives)",
                   duration_over ? "duration over" : (signal == SIGTERM ? "SIGTERM" : "SIGINT"));
      stop_requested = true;
      if (status.alarms > 0) flight.request_dump(afsd::recorder::DumpCause::kSigtermAfterAlarm);
      events.append("daemon", {{"event", "stop_requested"},
                               {"by", duration_over ? "duration" : (signal == SIGTERM ? "SIGTERM" : "SIGINT")}});
      if (dem) dem->request_stop();  // cancels a running point; joined once the loop has stopped
    } else if (signal == SIGHUP) {
      notifier.reloading();
      try {
        afsd::config::FeederConfig next = afsd::config::load_feeder_config(config_path);
        if (const auto key = restart_only_change(config, next)) {
          spdlog::error("reload refused: {} changed; that needs a restart (the running config stays)", *key);
          events.append("daemon", {{"event", "reload_refused"}, {"reason", *key + " changed; that needs a restart"}});
        } else {
          loop.parameters_input().publish(afsd::daemon::make_loop_parameters(next, ++version));
          config = std::move(next);
          bridge.publish_configuration(afsd::dds::make_configuration_sample(config));
          spdlog::info("reloaded {} as parameters version {}", config_path, version);
          events.append("daemon", {{"event", "reloaded"}, {"parameters_version", version}});
        }
      } catch (const afsd::config::ConfigError& e) {
        spdlog::error("reload refused, the running config stays: {}", e.what());
        events.append("daemon", {{"event", "reload_refused"}, {"reason", e.what()}});
      }
      notifier.ready(status_line(loop.status(), dem.get()));
    }
  }
  loop_thread.join();
  dem.reset();
  drain_logs(loop, nodes);
  const afsd::daemon::LoopStatus last = loop.status();
  if (last.lifecycle == Lifecycle::kFailed) {
    spdlog::error("failed: {}", last.failure.data[0] ? last.failure.data : "drives did not come up");
    events.append("daemon", {{"event", "failed"}, {"reason", last.failure.data}});
    return 1;
  }
  spdlog::info("stopped: drives disabled after {} cycles, {} overruns", last.cycles, last.overruns);
  // The last event of a clean run: after the recording a stop after an alarm asked for.
  flight.flush();
  events.append("daemon", {{"event", "stopped"}, {"cycles", last.cycles}, {"overruns", last.overruns}});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  afsd::systemd::install_default_logger("afsd-feederd");
  CLI::App app{"afsd-feederd: AFSD powder screw feeder controller and digital twin"};
  std::string config_path = afsd::config::default_config_path().string();
  double duration_s = 0.0;
  app.add_option("--config", config_path, "feeder config YAML")->capture_default_str();
  app.add_option("--duration-s", duration_s, "stop in sequence after this many seconds (0: run until SIGTERM)")
      ->check(CLI::Range(0.0, 1e9));
  bool check_only = false;
  app.add_flag("--check", check_only,
               "validate the config and the files it names, then exit: 0 valid, 2 not (FILE:LINE: the error)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "afsd-feederd: %s\n", e.what());
    return 2;
  }
  try {
    if (check_only) {
      const ValidatedConfig validated = load_validated(config_path);
      std::printf("%s: valid (powder %s, CAN %s)\n", config_path.c_str(), validated.config.powder.name.c_str(),
                  validated.config.can.interface.c_str());
      return 0;
    }
    return run(config_path, duration_s);
  } catch (const afsd::config::ConfigError& e) {
    spdlog::error("config: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
