// The main thread's watch on the CAN interface (docs/architecture.md section 6.4), outside the
// real-time loop because rtnetlink is a system call that may wait: a CAN controller's error counters
// (IFLA_CAN_BERR_COUNTER) once a second for afsd/loop_health, and the bus-off restart
// (can.bus_off_restart_ms): after that long in bus-off it restarts the interface, logs what it did
// in the event log and raises alarm 0xA01A through the loop.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "daemon/feeder_loop.hpp"
#include "daemon/recorder/event_log.hpp"
#include "drivers/can/can_link.hpp"

namespace afsd::daemon {

class CanWatch {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  // `link`: what read_can_link() said at start (its kind picks the restart and whether there are
  // counters to read).
  CanWatch(std::string interface, can::CanLink link, FeederLoop& loop, recorder::EventLog& events);

  // From the main thread's wait loop, with the loop's bus state and the config's
  // can.bus_off_restart_ms (reloadable).
  void poll(TimePoint now, can::BusState state, long bus_off_restart_ms);

 private:
  void restart(long bus_off_restart_ms);
  void report();

  std::string interface_;
  can::CanLink link_;
  FeederLoop& loop_;
  recorder::EventLog& events_;
  LinkReport report_;
  TimePoint next_counters_{};
  bool bus_off_ = false;
  TimePoint bus_off_since_{};  // or since the last restart, while bus-off lasts
};

}  // namespace afsd::daemon
