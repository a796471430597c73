// afsd-sim-drive: two simulated Delta ASD-A2 drives (screw and traverse) as CANopen slaves on a
// SocketCAN interface, the plant for hardware-in-the-loop tests:
//
//   afsd-sim-drive --interface vcan0 --node 1:screw --node 2:traverse [--config FILE] [--control PATH]
//
// Faults on command, at start (options) or at run time through a UNIX datagram control socket
// (--control PATH), one text command per datagram; a sender with a bound address gets "ok" or
// "error: ..." back:
//   heartbeat NODE on|off     stop / resume the heartbeat
//   sdo NODE on|off           stop / resume answering SDO requests
//   alarm NODE CODE           raise an alarm (EMCY + fault), CODE like 0x3230 (AL006)
//   pdo-drop NODE SHARE       drop this share (0..1) of the node's TPDOs
//   quit                      exit
// Events (boot-up, NMT and CiA 402 state changes, alarms, jam) go to stderr, one line each.
#include <CLI/CLI.hpp>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "config/feeder_config.hpp"
#include "config/yaml_reader.hpp"
#include "drivers/can/socketcan_bus.hpp"
#include "drivers/from_config.hpp"
#include "drivers/sim/sim_rig.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A UNIX datagram socket for fault commands; removed again on exit.
class ControlSocket {
 public:
  explicit ControlSocket(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof(addr.sun_path)) throw UsageError("--control path is too long: " + path);
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    ::unlink(path.c_str());
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      throw std::runtime_error("cannot bind the control socket " + path + ": " + std::strerror(errno));
    }
  }
  ~ControlSocket() {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  // The next command, if one is waiting; `reply` answers its sender.
  std::optional<std::string> receive() {
    char buffer[256];
    peer_len_ = sizeof(peer_);
    const ssize_t n = ::recvfrom(fd_, buffer, sizeof(buffer) - 1, 0, reinterpret_cast<sockaddr*>(&peer_), &peer_len_);
    if (n < 0) return std::nullopt;
    return std::string(buffer, static_cast<std::size_t>(n));
  }
  void reply(const std::string& text) {
    if (peer_len_ > sizeof(sa_family_t)) {
      ::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&peer_), peer_len_);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  sockaddr_un peer_{};
  socklen_t peer_len_ = 0;
};

struct Rig {
  std::unique_ptr<afsd::can::SocketCanBus> screw_bus, traverse_bus;
  std::unique_ptr<afsd::sim::SimRig> rig;
  afsd::sim::SimDrive* drive(long node) {
    if (node == rig->screw().config().node_id) return &rig->screw();
    if (node == rig->traverse().config().node_id) return &rig->traverse();
    return nullptr;
  }
};

long parse_number(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const long v = std::stol(text, &used, 0);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw UsageError(what + " '" + text + "' is not a number");
}

// Applies one fault command; throws UsageError with the reason when it is malformed.
bool apply_command(Rig& r, const std::string& line) {
  std::istringstream in(line);
  std::string verb, node_text, arg;
  in >> verb;
  if (verb == "quit") return false;
  in >> node_text >> arg;
  if (node_text.empty() || arg.empty()) throw UsageError("usage: heartbeat|sdo NODE on|off, alarm NODE CODE, pdo-drop NODE SHARE, quit");
  afsd::sim::SimDrive* d = r.drive(parse_number(node_text, "node"));
  if (d == nullptr) throw UsageError("no simulated drive with node ID " + node_text);
  if (verb == "heartbeat" || verb == "sdo") {
    if (arg != "on" && arg != "off") throw UsageError(verb + " takes on or off, not '" + arg + "'");
    if (verb == "heartbeat") {
      d->set_heartbeat_muted(arg == "off");
    } else {
      d->set_sdo_muted(arg == "off");
    }
  } else if (verb == "alarm") {
    const long code = parse_number(arg, "alarm code");
    if (code <= 0 || code > 0xFFFF) throw UsageError("alarm code " + arg + " is outside 0x0001..0xFFFF");
    d->raise_alarm(static_cast<std::uint16_t>(code));
  } else if (verb == "pdo-drop") {
    const double share = std::stod(arg);
    if (!(share >= 0.0 && share <= 1.0)) throw UsageError("pdo-drop share " + arg + " is outside 0..1");
    d->set_pdo_drop_share(share);
  } else {
    throw UsageError("unknown command '" + verb + "'");
  }
  return true;
}

// Reports what changed since the last call, one line per event.
class EventLog {
 public:
  void report(afsd::sim::SimRig& rig) {
    check("screw", rig.screw(), screw_);
    check("traverse", rig.traverse(), traverse_);
    if (rig.screw_load().jammed() != jammed_) {
      jammed_ = rig.screw_load().jammed();
      std::cerr << (jammed_ ? "screw: JAMMED (RF past RF_crit)" : "screw: jam cleared by reversing") << std::endl;
    }
  }

 private:
  struct Seen {
    afsd::canopen::NmtState nmt = afsd::canopen::NmtState::kBootUp;
    afsd::ds402::State state = afsd::ds402::State::kNotReadyToSwitchOn;
    std::uint16_t error = 0;
  };
  static void check(const char* name, const afsd::sim::SimDrive& d, Seen& seen) {
    if (d.nmt_state() != seen.nmt) {
      seen.nmt = d.nmt_state();
      std::cerr << name << ": NMT " << afsd::canopen::to_string(seen.nmt) << std::endl;
    }
    if (d.state() != seen.state) {
      seen.state = d.state();
      std::cerr << name << ": CiA 402 " << afsd::ds402::to_string(seen.state) << std::endl;
    }
    if (d.error_code() != seen.error) {
      seen.error = d.error_code();
      char code[8];
      std::snprintf(code, sizeof(code), "0x%04X", seen.error);
      std::cerr << name << ": error code " << code << std::endl;
    }
  }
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
  app.add_option("--interface", interface, "SocketCAN interface (vcan0, can0)")->capture_default_str();
  app.add_option("--node", nodes, "ID:ROLE, ROLE screw or traverse (once each); IDs default to the config's")
      ->expected(0, 2);
  app.add_option("--config", config_path, "afsd-feeder.yaml: rig, powder, gap, drives, simulation")->capture_default_str();
  app.add_option("--control", control_path, "UNIX datagram socket for fault commands (see the source header)");
  app.add_option("--period-us", period_us, "simulation step")->capture_default_str()->check(CLI::Range(100, 100000));
  app.add_option("--fault", startup_commands, "a fault command applied at start, e.g. \"pdo-drop 1 0.2\"");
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
    if (config.screw_drive.node_id == config.traverse_drive.node_id) {
      throw UsageError("screw and traverse need distinct node IDs");
    }
    if (interface == "sim") throw UsageError("--interface sim is the daemon's in-process mode; give a SocketCAN interface");

    const afsd::feeder::FeederModel model = config.model();
    afsd::can::SocketCanOptions options = afsd::drivers::socketcan_options(config);
    options.interface = interface;
    Rig r;
    // One socket per drive: they hear each other as separate nodes on the bus do.
    r.screw_bus = std::make_unique<afsd::can::SocketCanBus>(options);
    r.traverse_bus = std::make_unique<afsd::can::SocketCanBus>(options);
    r.rig = std::make_unique<afsd::sim::SimRig>(*r.screw_bus, *r.traverse_bus, afsd::drivers::rig_config(config), model);
    for (const std::string& c : startup_commands) apply_command(r, c);
    std::unique_ptr<ControlSocket> control;
    if (!control_path.empty()) control = std::make_unique<ControlSocket>(control_path);

    ::signal(SIGINT, on_signal);
    ::signal(SIGTERM, on_signal);
    std::cerr << "afsd-sim-drive: screw node " << config.screw_drive.node_id << ", traverse node "
              << config.traverse_drive.node_id << " on " << interface << std::endl;
    EventLog events;
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    bool running = true;
    while (running && !g_stop) {
      r.rig->step(std::chrono::steady_clock::now());
      events.report(*r.rig);
      while (control && running) {
        const auto command = control->receive();
        if (!command) break;
        try {
          running = apply_command(r, *command);
          control->reply("ok");
        } catch (const std::exception& e) {
          control->reply(std::string("error: ") + e.what());
        }
      }
      next.tv_nsec += period_us * 1000;
      while (next.tv_nsec >= 1'000'000'000L) {
        next.tv_nsec -= 1'000'000'000L;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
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
