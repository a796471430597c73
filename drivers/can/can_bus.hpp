// The CAN bus seen by the CANopen master and the simulated drives: one interface, two real
// implementations (SocketCAN on a kernel interface, and an in-process bus for tests and the daemon's
// simulation mode).
//
// Real-time contract: send(), receive() and state() never block and never allocate; they may be
// called from the 500 Hz loop. Construction and set_filters() are setup-time calls (they may
// allocate and throw).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

namespace afsd::can {

// One classic CAN frame (CANopen uses 11-bit identifiers and at most 8 data bytes).
struct Frame {
  std::uint32_t id = 0;  // 11-bit identifier (29-bit when extended)
  std::uint8_t len = 0;  // data length, 0..8
  bool extended = false;
  bool rtr = false;
  std::array<std::uint8_t, 8> data{};
  // Reception time, CLOCK_REALTIME (ns since the Unix epoch): SO_TIMESTAMPNS on SocketCAN, the
  // time of receive() on the in-process bus. Zero on frames being sent.
  std::chrono::nanoseconds timestamp{0};
};

// Controller states as ISO 11898 defines them, plus "down" for an interface that is not up.
enum class BusState : std::uint8_t { kErrorActive, kErrorWarning, kErrorPassive, kBusOff, kDown };
const char* to_string(BusState state);

// The controller's error counters (ISO 11898-1 transmit / receive error counters, TEC / REC).
struct ErrorCounters {
  bool known = false;  // false until the controller reported them
  std::uint16_t tx = 0;
  std::uint16_t rx = 0;
};

// Receive filter: a frame passes when (frame.id & mask) == (id & mask), or, inverted (SocketCAN's
// CAN_INV_FILTER), when it does not.
struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool inverted = false;
  bool matches(std::uint32_t frame_id) const { return ((frame_id & mask) == (id & mask)) != inverted; }
};

enum class SendStatus : std::uint8_t {
  kOk,
  kQueueFull,  // transmit queue full (ENOBUFS): the frame was not sent, retry next cycle
  kBusOff,     // the controller is bus-off: nothing goes out until it recovers
  kDown,       // the interface is down
};
const char* to_string(SendStatus status);

struct BusStatistics {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t receive_overflows = 0;  // frames the receiver had no room for
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off_events = 0;
  std::uint64_t recoveries = 0;  // returns to error-active after bus-off or down
};

// Setup errors (no interface, no kernel CAN, interface down): thrown by constructors only.
class CanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Queues one frame for transmission. Never blocks.
  virtual SendStatus send(const Frame& frame) = 0;
  // Takes the next received frame into `out`; false when none is waiting. Never blocks. Error
  // frames are consumed here and turned into state() changes; they are never returned.
  virtual bool receive(Frame& out) = 0;
  virtual BusState state() const = 0;
  virtual const BusStatistics& statistics() const = 0;
  // Replaces the receive filters; an empty list passes everything. Setup time only.
  virtual void set_filters(std::span<const Filter> filters) = 0;
  // The error counters the last error frame carried; unknown on a bus without a controller.
  virtual ErrorCounters error_counters() const { return {}; }
};

// Applies one SocketCAN error frame (CAN_ERR_FLAG set; linux/can/error.h layout) to a bus state:
// bus-off, restarted, and the controller bits of data[1] (warning, passive, back to active).
// Frames that say nothing about the controller state leave it unchanged.
BusState apply_error_frame(BusState current, std::uint32_t error_class, const std::array<std::uint8_t, 8>& data);
// The error counters of one error frame: TEC in data[6] and REC in data[7] when its class has
// CAN_ERR_CNT (Linux 6.1 on) or CAN_ERR_CRTL (whose frames carry them on older kernels too), zeros
// after CAN_ERR_RESTARTED; none for other classes.
std::optional<ErrorCounters> error_counters_of(std::uint32_t error_class, const std::array<std::uint8_t, 8>& data);

}  // namespace afsd::can
