// The kernel's view of a CAN interface, read through rtnetlink (RTM_GETLINK, the attributes of
// <linux/can/netlink.h>, as `ip -details link show` prints them): its link kind, its bit rate and its
// controller state. rtnetlink directly, not libsocketcan: two attributes need no library.
//
// A vcan interface has no bit timing (nothing is clocked onto a wire): bitrate_bit_s stays empty and
// check_bitrate() has nothing to compare, which the caller reports (docs/configuration.md, can:).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "drivers/can/can_bus.hpp"

namespace afsd::can {

struct CanLink {
  std::string kind;                            // IFLA_INFO_KIND: "can" (a controller), "vcan", ...
  std::optional<std::uint32_t> bitrate_bit_s;  // IFLA_CAN_BITTIMING; none on vcan
  std::optional<std::uint32_t> state;          // IFLA_CAN_STATE (enum can_state); none on vcan
  ErrorCounters error_counters;                // IFLA_CAN_BERR_COUNTER (TEC, REC); unknown on vcan
};

// "error-active", "error-warning", "error-passive", "bus-off", "stopped", "sleeping".
const char* can_state_text(std::uint32_t state);

// Asks the kernel about `interface`. Throws CanError naming the interface when it does not exist
// or the kernel does not answer.
CanLink read_can_link(const std::string& interface);

// Parses the kernel's answer to RTM_GETLINK (one or more netlink messages). Throws CanError on a
// netlink error message or one that is cut short.
CanLink parse_can_link(std::span<const std::uint8_t> reply);

// Restarts `interface` after a bus-off (can.bus_off_restart_ms): a CAN controller (kind "can") by
// IFLA_CAN_RESTART, as `ip link set IF type can restart` does (the kernel refuses it unless the
// controller is bus-off and has no restart-ms of its own); any other kind (vcan) by setting the link
// down and up again. Needs CAP_NET_ADMIN. Returns what it did ("IFLA_CAN_RESTART", "link down/up");
// throws CanError naming the interface and the kernel's reason when refused. Blocks for at most a
// second per request: not for the real-time loop.
std::string restart_can_link(const std::string& interface, const CanLink& link);

// Why the interface cannot carry the configured bit rate: empty when it runs at bitrate_kbit_s or
// has no bit timing to compare (vcan); else a message naming the interface and both rates.
std::string bitrate_mismatch(const CanLink& link, const std::string& interface, long bitrate_kbit_s);

}  // namespace afsd::can
