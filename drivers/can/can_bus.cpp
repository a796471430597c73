#include "drivers/can/can_bus.hpp"

#include <linux/can/error.h>

namespace afsd::can {

const char* to_string(BusState state) {
  switch (state) {
    case BusState::kErrorActive: return "error-active";
    case BusState::kErrorWarning: return "error-warning";
    case BusState::kErrorPassive: return "error-passive";
    case BusState::kBusOff: return "bus-off";
    case BusState::kDown: return "down";
  }
  return "unknown";
}

const char* to_string(SendStatus status) {
  switch (status) {
    case SendStatus::kOk: return "ok";
    case SendStatus::kQueueFull: return "transmit queue full";
    case SendStatus::kBusOff: return "bus-off";
    case SendStatus::kDown: return "interface down";
  }
  return "unknown";
}

BusState apply_error_frame(BusState current, std::uint32_t error_class, const std::array<std::uint8_t, 8>& data) {
  if (error_class & CAN_ERR_BUSOFF) return BusState::kBusOff;
  if (error_class & CAN_ERR_RESTARTED) return BusState::kErrorActive;
  if (error_class & CAN_ERR_CRTL) {
    const std::uint8_t crtl = data[1];
    if (crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) return BusState::kErrorPassive;
    if (crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) return BusState::kErrorWarning;
    if (crtl & CAN_ERR_CRTL_ACTIVE) return BusState::kErrorActive;
  }
  return current;
}

std::optional<ErrorCounters> error_counters_of(std::uint32_t error_class, const std::array<std::uint8_t, 8>& data) {
  // A restarted controller starts from zero; its frame carries zeros.
  if ((error_class & (CAN_ERR_CNT | CAN_ERR_CRTL | CAN_ERR_RESTARTED)) == 0) return std::nullopt;
  return ErrorCounters{true, data[6], data[7]};
}

}  // namespace afsd::can
