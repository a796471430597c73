// CanBus on a raw AF_CAN socket bound to one kernel interface (can0, vcan0).
//
// Error frames are enabled (CAN_RAW_ERR_FILTER) and decoded into state() and error_counters(); the socket is
// non-blocking and receives kernel timestamps (SO_TIMESTAMPNS). Recovery: after bus-off the kernel
// restarts the controller (restart-ms, or `ip link set can0 type can restart`) and sends a
// "restarted" error frame, which returns the state to error-active; when the interface goes down
// (ENETDOWN) the bus reports kDown and re-checks the interface flags every recovery interval until
// it is up again. Both recoveries are counted in statistics().recoveries.
#pragma once

#include <chrono>
#include <string>

#include "drivers/can/can_bus.hpp"

namespace afsd::can {

struct SocketCanOptions {
  std::string interface = "vcan0";
  // How often receive() re-checks a down interface (one ioctl, non-blocking).
  std::chrono::milliseconds recovery_check_interval{100};
};

class SocketCanBus final : public CanBus {
 public:
  // Throws CanError with a message naming the cause: no SocketCAN in this kernel (with the pointer
  // to the User-Mode Linux recipe), no such interface, interface down, or a socket error.
  explicit SocketCanBus(const SocketCanOptions& options);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  SendStatus send(const Frame& frame) override;
  bool receive(Frame& out) override;
  BusState state() const override { return state_; }
  const BusStatistics& statistics() const override { return stats_; }
  void set_filters(std::span<const Filter> filters) override;
  ErrorCounters error_counters() const override { return counters_; }
  // The socket, for a caller that waits for frames in poll() (afsd-sim-drive); receive() reads them.
  int fd() const { return fd_; }

 private:
  void enter(BusState next);
  void check_interface_up();

  SocketCanOptions options_;
  int fd_ = -1;
  BusState state_ = BusState::kErrorActive;
  BusStatistics stats_;
  ErrorCounters counters_;
  std::chrono::steady_clock::time_point next_recovery_check_{};
};

}  // namespace afsd::can
