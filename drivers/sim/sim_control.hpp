// Faults on command for the simulated rig (tests and demonstrations), one text command per UNIX
// datagram; a sender with a bound address gets "ok" or "error: ..." back:
//   heartbeat NODE on|off     stop / resume the heartbeat
//   sdo NODE on|off           stop / resume answering SDO requests
//   master-heartbeat NODE on|off   stop / resume hearing the master's heartbeat (its consumer fires)
//   alarm NODE CODE           raise an alarm (EMCY + fault), CODE like 0x3230 (AL006)
//   pdo-drop NODE SHARE       drop this share (0..1) of the node's TPDOs
//   quit                      ask the owner to exit
// Shared by afsd-sim-drive and the daemon's embedded simulation (can.interface: sim). The fault
// setters of SimDrive are atomics, so commands may be applied from any thread.
#pragma once

#include <sys/socket.h>
#include <sys/un.h>

#include <optional>
#include <stdexcept>
#include <string>

#include "drivers/sim/sim_rig.hpp"

namespace afsd::sim {

struct FaultCommandError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Applies one command to the rig; false for "quit". Throws FaultCommandError naming what is wrong.
bool apply_fault_command(SimRig& rig, const std::string& line);

class ControlSocket {
 public:
  // Binds a non-blocking datagram socket at `path` (an old file there is replaced); throws
  // std::runtime_error when that fails. The file is removed again by the destructor.
  explicit ControlSocket(const std::string& path);
  ~ControlSocket();
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  // Applies every waiting command and answers each; false once a "quit" came.
  bool serve(SimRig& rig);
  // The socket, for a caller that waits for commands in poll().
  int fd() const { return fd_; }

 private:
  std::optional<std::string> receive();
  void reply(const std::string& text);

  std::string path_;
  int fd_ = -1;
  sockaddr_un peer_{};
  socklen_t peer_len_ = 0;
};

}  // namespace afsd::sim
