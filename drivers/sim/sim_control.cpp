#include "drivers/sim/sim_control.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

namespace afsd::sim {

namespace {

long parse_number(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const long v = std::stol(text, &used, 0);
    if (used == text.size()) return v;
  } catch (const std::exception&) {}
  throw FaultCommandError(what + " '" + text + "' is not a number");
}

SimDrive* drive_of(SimRig& rig, long node) {
  if (node == rig.screw().config().node_id) return &rig.screw();
  if (node == rig.traverse().config().node_id) return &rig.traverse();
  return nullptr;
}

}  // namespace

bool apply_fault_command(SimRig& rig, const std::string& line) {
  std::istringstream in(line);
  std::string verb, node_text, arg;
  in >> verb;
  if (verb == "quit") return false;
  in >> node_text >> arg;
  if (node_text.empty() || arg.empty()) {
    throw FaultCommandError(
        "usage: heartbeat|sdo|master-heartbeat NODE on|off, alarm NODE CODE, pdo-drop NODE SHARE, quit");
  }
  SimDrive* d = drive_of(rig, parse_number(node_text, "node"));
  if (d == nullptr) throw FaultCommandError("no simulated drive with node ID " + node_text);
  if (verb == "heartbeat" || verb == "sdo" || verb == "master-heartbeat") {
    if (arg != "on" && arg != "off") throw FaultCommandError(verb + " takes on or off, not '" + arg + "'");
    if (verb == "heartbeat") {
      d->set_heartbeat_muted(arg == "off");
    } else if (verb == "sdo") {
      d->set_sdo_muted(arg == "off");
    } else {
      d->set_master_heartbeat_deaf(arg == "off");
    }
  } else if (verb == "alarm") {
    const long code = parse_number(arg, "alarm code");
    if (code <= 0 || code > 0xFFFF) throw FaultCommandError("alarm code " + arg + " is outside 0x0001..0xFFFF");
    d->raise_alarm(static_cast<std::uint16_t>(code));
  } else if (verb == "pdo-drop") {
    double share = -1.0;
    try {
      share = std::stod(arg);
    } catch (const std::exception&) {}
    if (!(share >= 0.0 && share <= 1.0)) throw FaultCommandError("pdo-drop share " + arg + " is outside 0..1");
    d->set_pdo_drop_share(share);
  } else {
    throw FaultCommandError("unknown command '" + verb + "'");
  }
  return true;
}

ControlSocket::ControlSocket(const std::string& path) : path_(path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof(addr.sun_path)) throw std::runtime_error("control socket path is too long: " + path);
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  ::unlink(path.c_str());
  if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string reason = std::strerror(errno);
    if (fd_ >= 0) ::close(fd_);
    throw std::runtime_error("cannot bind the control socket " + path + ": " + reason);
  }
}

ControlSocket::~ControlSocket() {
  ::close(fd_);
  ::unlink(path_.c_str());
}

std::optional<std::string> ControlSocket::receive() {
  char buffer[256];
  peer_len_ = sizeof(peer_);
  const ssize_t n = ::recvfrom(fd_, buffer, sizeof(buffer) - 1, 0, reinterpret_cast<sockaddr*>(&peer_), &peer_len_);
  if (n < 0) return std::nullopt;
  return std::string(buffer, static_cast<std::size_t>(n));
}

void ControlSocket::reply(const std::string& text) {
  if (peer_len_ > sizeof(sa_family_t)) {
    ::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&peer_), peer_len_);
  }
}

bool ControlSocket::serve(SimRig& rig) {
  for (;;) {
    const auto command = receive();
    if (!command) return true;
    try {
      const bool keep_running = apply_fault_command(rig, *command);
      reply("ok");
      if (!keep_running) return false;
    } catch (const FaultCommandError& e) {
      reply(std::string("error: ") + e.what());
    }
  }
}

}  // namespace afsd::sim
