// Validation of operator commands (docs/architecture.md section 7: every command is validated (range,
// units, state) and a rejected one gets a reply and an alarm with the reason). A rejected command
// changes nothing.
// Runs on the loop thread: no allocation, reasons are formatted into fixed buffers.
#pragma once

#include "daemon/loop_parameters.hpp"
#include "dds/samples.hpp"

namespace afsd::daemon {

// What the operator has asked for; the loop turns it into setpoints each cycle.
struct OperatorSettings {
  control::OperatorRequest request;
  double gap_mm = 3.0;
  std::size_t powder_index = 0;
};

// The loop state a command is judged against.
struct CommandContext {
  bool running = false;        // drives enabled and the loop in control (not booting or stopping)
  bool safe_stopped = false;   // after a fault: enable asks for a restart of the drives
  bool fault_present = false;  // the cause of the safe stop is still there (a heartbeat, the bus)
  bool jam_locked_out = false;
  // Commissioning (SDO, NMT reset): the drives' node IDs, whether the master has booted them and is
  // not booting them now, and whether both axes stand still.
  std::uint16_t screw_node = 0;
  std::uint16_t traverse_node = 0;
  bool drives_booted = false;
  bool axes_standing = false;
};

// An accepted SDO transfer for the master (docs/architecture.md section 6.3).
struct SdoRequest {
  std::uint16_t node = 0;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  bool upload = true;
  std::uint32_t value = 0;  // download: the value's bytes, little-endian
  std::uint8_t size = 0;    // download: 1, 2 or 4
};

struct CommandOutcome {
  bool accepted = false;
  dds::FixedText<48> field;     // the offending field when rejected
  dds::FixedText<192> reason;   // why, with the allowed range
  bool clear_jam = false;       // accepted clear-jam
  bool restart_drives = false;  // accepted enable after a safe stop
  bool ack_alarm = false;
  std::uint32_t ack_code = 0;  // 0 = all
  bool dump = false;           // accepted dump: the flight recorder writes its window
  bool sdo = false;            // accepted SDO read or write: the master runs `sdo_request`, the reply waits for it
  SdoRequest sdo_request;
  bool nmt_reset = false;  // accepted NMT reset of `sdo_request.node`: the master boots it again
};

// Checks `command` and, when it is valid, applies it to `settings`.
CommandOutcome apply_command(const dds::CommandSample& command, const LoopParameters& parameters,
                             const CommandContext& context, OperatorSettings& settings);

}  // namespace afsd::daemon
