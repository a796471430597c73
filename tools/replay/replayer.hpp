// afsd-replay's engine: a recorded CAN trace through the decoders the daemon runs on the bus
// (canopen::decode_heartbeat / decode_emcy / decode_nmt, the ASD-A2 drivers' TPDO decoding and CiA
// 402 state machine, the alarm table) and through the daemon's jam supervisor, stepped on every SYNC
// of the trace with the torque, speed and commanded speed the frames carry. What it reports: each
// drive's CiA 402 state changes, 0x603F changes, EMCYs, NMT states and commands, heartbeat losses
// (no heartbeat for canopen.heartbeat_consumer_timeout_ms) and the jam supervisor's events.
//
// Frames are told apart by COB-ID, not by the R/T mark, so a plain candump of the rig replays too.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/feeder_config.hpp"
#include "tools/replay/candump_log.hpp"

namespace afsd::replay {

struct ReplayEvent {
  std::int64_t time_unix_ns = 0;
  std::string source;      // "screw", "traverse", "master", "bus"
  std::string kind;        // "state", "error_code", "emcy", "nmt_state", "nmt_command", "heartbeat_lost",
                           // "heartbeat_regained", "jam_detected", "jam_cleared", "jam_locked_out"
  std::string text;        // what a person reads
  std::uint32_t code = 0;  // EMCY / 0x603F code, the daemon's alarm code for the jam events
  std::string from;        // state changes
  std::string to;
};

struct ReplaySummary {
  std::size_t frames = 0;
  std::size_t tpdos = 0;
  std::size_t syncs = 0;
  std::size_t emcys = 0;
  std::size_t other = 0;  // frames of no node the config names, SDO traffic
  std::int64_t first_ns = 0;
  std::int64_t last_ns = 0;
};

class Replayer {
 public:
  // The node IDs, the drives' units and the jam settings come from the config.
  explicit Replayer(const config::FeederConfig& config);
  ~Replayer();
  Replayer(const Replayer&) = delete;
  Replayer& operator=(const Replayer&) = delete;

  // One frame, in trace order; its events are appended to events().
  void feed(const LoggedFrame& frame);

  const std::vector<ReplayEvent>& events() const { return events_; }
  const ReplaySummary& summary() const { return summary_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<ReplayEvent> events_;
  ReplaySummary summary_;
};

}  // namespace afsd::replay
