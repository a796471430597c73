// afsd-sim-drive: two simulated Delta ASD-A2 drives (screw and traverse) as CANopen slaves on a
// SocketCAN interface, the plant for hardware-in-the-loop tests:
//
//   afsd-sim-drive --interface vcan0 --node 1:screw --node 2:traverse [--config FILE] [--control PATH]
//                  [--screw-serial N] [--traverse-serial N]
//
// Both answer Delta's identity in 0x1018 (vendor 0x000001DD, the ASD-A2 product code); the serials
// (sub 4) come from simulation.*_serial_number of the config unless given here (hex or decimal).
//
// Faults on command, at start (--fault) or at run time through a UNIX datagram control socket
// (--control PATH): the commands of drivers/sim/sim_control.hpp.
// Events (boot-up, NMT and CiA 402 state changes, alarms, a lost master heartbeat, standstill and
// turning again, jam) go to stderr, one line each, after the CLOCK_MONOTONIC time in seconds:
//   [1234.567890] screw: lost the master's heartbeat (silent 301.0 ms, step 2.1 ms, at 1500 rpm,
//                 quick stop 20000 rpm/s): reaction 0x6007 = 3
//   [1234.643000] screw: standstill (step 1.9 ms)
// Each event is found by one step; "step" is how far that step advanced (SimDrive::last_step_ms),
// so a test can bound the consumer (silence <= timeout + step) and the ramp (<= rpm / deceleration
// + the standstill step) exactly, however long a stalled guest made the steps. Speeds are the
// motor's.
#include <poll.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "config/feeder_config.hpp"
#include "drivers/can/socketcan_bus.hpp"
#include "drivers/from_config.hpp"
#include "drivers/sim/sim_control.hpp"
#include "drivers/sim/sim_rig.hpp"
#include "models/yaml/yaml_reader.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

long parse_number(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const long v = std::stol(text, &used, 0);
    if (used == text.size()) return v;
  } catch (const std::exception&) {}
  throw UsageError(what + " '" + text + "' is not a number");
}

// Reports what changed since the last call, one line per event, stamped with `now`.
class EventLog {
 public:
  void report(afsd::sim::SimRig& rig, std::chrono::steady_clock::time_point now) {
    std::snprintf(stamp_, sizeof(stamp_), "[%.6f] ", std::chrono::duration<double>(now.time_since_epoch()).count());
    check("screw", rig.screw(), screw_);
    check("traverse", rig.traverse(), traverse_);
    if (rig.screw_load().jammed() != jammed_) {
      jammed_ = rig.screw_load().jammed();
      std::cerr << stamp_ << (jammed_ ? "screw: JAMMED (RF past RF_crit)" : "screw: jam cleared by reversing")
                << std::endl;
    }
  }

 private:
  struct Seen {
    afsd::canopen::NmtState nmt = afsd::canopen::NmtState::kBootUp;
    afsd::ds402::State state = afsd::ds402::State::kNotReadyToSwitchOn;
    std::uint16_t error = 0;
    std::uint64_t master_losses = 0;
    bool turning = false;
  };
  void check(const char* name, const afsd::sim::SimDrive& d, Seen& seen) {
    if (d.master_heartbeat_losses() != seen.master_losses) {
      seen.master_losses = d.master_heartbeat_losses();
      std::cerr << stamp_ << name << ": lost the master's heartbeat (silent " << d.master_silence_ms() << " ms, step "
                << d.last_step_ms() << " ms, at " << d.motor_rpm() << " rpm, quick stop "
                << d.config().quick_stop_deceleration_rpm_s
                << " rpm/s): reaction 0x6007 = " << d.abort_connection_option() << std::endl;
    }
    if (d.nmt_state() != seen.nmt) {
      seen.nmt = d.nmt_state();
      std::cerr << stamp_ << name << ": NMT " << afsd::canopen::to_string(seen.nmt) << std::endl;
    }
    if (d.state() != seen.state) {
      seen.state = d.state();
      std::cerr << stamp_ << name << ": CiA 402 " << afsd::ds402::to_string(seen.state) << std::endl;
    }
    if (d.error_code() != seen.error) {
      seen.error = d.error_code();
      char code[8];
      std::snprintf(code, sizeof(code), "0x%04X", seen.error);
      std::cerr << stamp_ << name << ": error code " << code << std::endl;
    }
    if ((d.motor_rpm() != 0.0) != seen.turning) {
      seen.turning = d.motor_rpm() != 0.0;
      std::cerr << stamp_ << name << (seen.turning ? ": turning" : ": standstill") << " (step " << d.last_step_ms()
                << " ms)" << std::endl;
    }
  }
  char stamp_[32] = "";
  Seen screw_, traverse_;
  bool jammed_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Two simulated Delta ASD-A2 drives (screw, traverse) as CANopen slaves on SocketCAN"};
  std::string interface = "vcan0";
  std::vector<std::string> nodes;
  std::string config_path = afsd::config::default_config_path().string();
  std::string control_path;
  long period_us = 1000;
  std::vector<std::string> startup_commands;
  std::optional<std::uint32_t> screw_serial, traverse_serial;
  app.add_option("--interface", interface, "SocketCAN interface (vcan0, can0)")->capture_default_str();
  app.add_option("--node", nodes, "ID:ROLE, ROLE screw or traverse (once each); IDs default to the config's")
      ->expected(0, 2);
  app.add_option("--config", config_path, "afsd-feeder.yaml: rig, powder, gap, drives, simulation")
      ->capture_default_str();
  app.add_option("--control", control_path, "UNIX datagram socket for fault commands (see the source header)");
  app.add_option("--period-us", period_us, "longest time between two simulation steps (a frame steps at once)")
      ->capture_default_str()
      ->check(CLI::Range(100, 100000));
  app.add_option("--fault", startup_commands, "a fault command applied at start, e.g. \"pdo-drop 1 0.2\"");
  app.add_option("--screw-serial", screw_serial, "0x1018 sub 4 of the screw drive (default: the config's)");
  app.add_option("--traverse-serial", traverse_serial, "0x1018 sub 4 of the traverse drive (default: the config's)");
  CLI11_PARSE(app, argc, argv);

  try {
    afsd::config::FeederConfig config = afsd::config::load_feeder_config(config_path);
    for (const std::string& n : nodes) {
      const auto colon = n.find(':');
      if (colon == std::string::npos) throw UsageError("--node " + n + ": expected ID:ROLE, e.g. 1:screw");
      const long id = parse_number(n.substr(0, colon), "--node ID");
      if (id < 1 || id > 127) throw UsageError("--node " + n + ": node ID outside 1..127");
      const std::string role = n.substr(colon + 1);
      if (role == "screw") {
        config.screw_drive.node_id = id;
      } else if (role == "traverse") {
        config.traverse_drive.node_id = id;
      } else {
        throw UsageError("--node " + n + ": role must be screw or traverse");
      }
    }
    if (screw_serial) config.simulation.screw_serial_number = *screw_serial;
    if (traverse_serial) config.simulation.traverse_serial_number = *traverse_serial;
    if (config.screw_drive.node_id == config.traverse_drive.node_id) {
      throw UsageError("screw and traverse need distinct node IDs");
    }
    if (interface == "sim")
      throw UsageError("--interface sim is the daemon's in-process mode; give a SocketCAN interface");

    const afsd::feeder::FeederModel model = config.model();
    afsd::can::SocketCanOptions options = afsd::drivers::socketcan_options(config);
    options.interface = interface;
    // One socket per drive: they hear each other as separate nodes on the bus do.
    afsd::can::SocketCanBus screw_bus(options);
    afsd::can::SocketCanBus traverse_bus(options);
    afsd::sim::SimRig rig(screw_bus, traverse_bus, afsd::drivers::rig_config(config), model);
    for (const std::string& c : startup_commands) {
      try {
        afsd::sim::apply_fault_command(rig, c);
      } catch (const afsd::sim::FaultCommandError& e) {
        throw UsageError(std::string("--fault: ") + e.what());
      }
    }
    std::unique_ptr<afsd::sim::ControlSocket> control;
    if (!control_path.empty()) control = std::make_unique<afsd::sim::ControlSocket>(control_path);

    ::signal(SIGINT, on_signal);
    ::signal(SIGTERM, on_signal);
    std::cerr << "afsd-sim-drive: screw node " << config.screw_drive.node_id << ", traverse node "
              << config.traverse_drive.node_id << " on " << interface << " (serials "
              << config.simulation.screw_serial_number << ", " << config.simulation.traverse_serial_number << ")"
              << std::endl;
    EventLog events;
    // The drives answer a frame (SYNC, SDO, NMT) when it arrives, as real ones do, and step their
    // motion and heartbeats at least every --period-us in between: ppoll() on both sockets and the
    // control socket until the next step is due. The rig steps with the time measured, so after a
    // stall the schedule starts again from now instead of running each missed step at once: at
    // SCHED_FIFO in a one-CPU User-Mode Linux guest that catching up starved everything else.
    std::array<pollfd, 3> waits{
        {{screw_bus.fd(), POLLIN, 0}, {traverse_bus.fd(), POLLIN, 0}, {control ? control->fd() : -1, POLLIN, 0}}};
    const std::chrono::microseconds period(period_us);
    auto next_step = std::chrono::steady_clock::now();
    bool running = true;
    while (running && !g_stop) {
      const auto now = std::chrono::steady_clock::now();
      rig.step(now);
      events.report(rig, now);
      if (control) running = control->serve(rig);
      if (now >= next_step) next_step = now + period;
      // From the step's own time: one clock read per step (each is a system call in the guest).
      const auto wait_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(next_step - now).count();
      const timespec timeout{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
      if (::ppoll(waits.data(), waits.size(), &timeout, nullptr) < 0 && errno != EINTR) {
        throw std::runtime_error(std::string("ppoll: ") + std::strerror(errno));
      }
    }
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "afsd-sim-drive: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "afsd-sim-drive: " << e.what() << std::endl;
    return 1;
  }
}
