// Test helper for real SocketCAN (inside User-Mode Linux): error frames as a CAN controller reports
// them, sent from a raw socket of the test's own. Every socket with an error filter on the interface
// (the master's and the simulated drives') receives them.
#pragma once

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>

namespace afsd::test {

// `tec` / `rec`: the error counters the frame reports (data[6], data[7]), as a controller's do.
inline void inject_error_frame(canid_t error_class, std::uint8_t controller_bits = 0, std::uint8_t tec = 0,
                               std::uint8_t rec = 0, const char* interface = "vcan0") {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(fd, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(interface));
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | error_class;
  f.len = CAN_ERR_DLC;
  f.data[1] = controller_bits;
  f.data[6] = tec;
  f.data[7] = rec;
  ASSERT_EQ(::write(fd, &f, sizeof(f)), static_cast<ssize_t>(sizeof(f)));
  ::close(fd);
}

}  // namespace afsd::test
