#include "drivers/can/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace afsd::can {

namespace {

constexpr const char* kNoKernelCan =
    "this kernel has no SocketCAN (socket(PF_CAN) failed: address family not supported). Load the "
    "can, can-raw and vcan modules, or run on User-Mode Linux as docs/hil.md describes "
    "(section \"CAN without kernel CAN\": scripts/uml-run.sh)";

std::string errno_text(int err) { return std::strerror(err); }

bool interface_up(int fd, const std::string& name) {
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) != 0) return false;
  return (ifr.ifr_flags & IFF_UP) != 0;
}

}  // namespace

SocketCanBus::SocketCanBus(const SocketCanOptions& options) : options_(options) {
  if (options_.interface.empty() || options_.interface.size() >= IFNAMSIZ) {
    throw CanError("CAN interface name '" + options_.interface + "' is empty or longer than " +
                   std::to_string(IFNAMSIZ - 1) + " characters");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) throw CanError(kNoKernelCan);
    throw CanError("cannot open a CAN socket: " + errno_text(err));
  }
  const unsigned index = ::if_nametoindex(options_.interface.c_str());
  if (index == 0) {
    ::close(fd_);
    throw CanError("no such CAN interface '" + options_.interface + "' (for a virtual bus: ip link add dev " +
                   options_.interface + " type vcan && ip link set up " + options_.interface + ")");
  }
  if (!interface_up(fd_, options_.interface)) {
    ::close(fd_);
    throw CanError("CAN interface '" + options_.interface + "' is down (ip link set up " + options_.interface + ")");
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  const int on = 1;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) != 0 ||
      ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on)) != 0) {
    const int err = errno;
    ::close(fd_);
    throw CanError("cannot configure the CAN socket on '" + options_.interface + "': " + errno_text(err));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int err = errno;
    ::close(fd_);
    throw CanError("cannot bind a CAN socket to '" + options_.interface + "': " + errno_text(err));
  }
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

void SocketCanBus::set_filters(std::span<const Filter> filters) {
  std::vector<can_filter> kernel(filters.size());
  for (std::size_t i = 0; i < filters.size(); ++i) {
    kernel[i].can_id = filters[i].id | (filters[i].inverted ? CAN_INV_FILTER : 0U);
    kernel[i].can_mask = filters[i].mask;
  }
  // No filters at all means "pass everything", which the kernel spells as one all-zero filter.
  const can_filter pass_all{0, 0};
  const void* data = kernel.empty() ? static_cast<const void*>(&pass_all) : kernel.data();
  const socklen_t size = static_cast<socklen_t>(kernel.empty() ? sizeof(pass_all) : kernel.size() * sizeof(can_filter));
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, data, size) != 0) {
    throw CanError("cannot set CAN filters on '" + options_.interface + "': " + errno_text(errno));
  }
}

void SocketCanBus::enter(BusState next) {
  if (next == state_) return;
  if (next == BusState::kBusOff) ++stats_.bus_off_events;
  if (next == BusState::kErrorActive && (state_ == BusState::kBusOff || state_ == BusState::kDown)) {
    ++stats_.recoveries;
  }
  state_ = next;
}

void SocketCanBus::check_interface_up() {
  const auto now = std::chrono::steady_clock::now();
  if (now < next_recovery_check_) return;
  next_recovery_check_ = now + options_.recovery_check_interval;
  if (interface_up(fd_, options_.interface)) enter(BusState::kErrorActive);
}

SendStatus SocketCanBus::send(const Frame& frame) {
  if (state_ == BusState::kBusOff) {
    ++stats_.send_failures;
    return SendStatus::kBusOff;
  }
  can_frame out{};
  out.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.rtr ? CAN_RTR_FLAG : 0u);
  out.len = frame.len;
  std::memcpy(out.data, frame.data.data(), 8);
  const ssize_t n = ::send(fd_, &out, sizeof(out), MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof(out))) {
    if (state_ == BusState::kDown) enter(BusState::kErrorActive);
    ++stats_.frames_sent;
    return SendStatus::kOk;
  }
  ++stats_.send_failures;
  if (errno == ENETDOWN || errno == ENODEV) {
    enter(BusState::kDown);
    return SendStatus::kDown;
  }
  return SendStatus::kQueueFull;  // ENOBUFS / EAGAIN: the queue drains by itself
}

bool SocketCanBus::receive(Frame& out) {
  if (state_ == BusState::kDown) check_interface_up();
  for (;;) {
    can_frame in{};
    iovec iov{&in, sizeof(in)};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == ENETDOWN || errno == ENODEV) enter(BusState::kDown);
      return false;
    }
    if (n != static_cast<ssize_t>(sizeof(in))) continue;  // not a classic CAN frame
    if (in.can_id & CAN_ERR_FLAG) {
      ++stats_.error_frames;
      std::array<std::uint8_t, 8> data{};
      std::memcpy(data.data(), in.data, 8);
      enter(apply_error_frame(state_, in.can_id & CAN_ERR_MASK, data));
      if (const auto counters = error_counters_of(in.can_id & CAN_ERR_MASK, data)) counters_ = *counters;
      continue;
    }
    // Traffic from the bus proves the interface is back even before the flag check runs.
    if (state_ == BusState::kDown) enter(BusState::kErrorActive);
    out.extended = (in.can_id & CAN_EFF_FLAG) != 0;
    out.rtr = (in.can_id & CAN_RTR_FLAG) != 0;
    out.id = in.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    out.len = in.len > 8 ? 8 : in.len;
    std::memcpy(out.data.data(), in.data, 8);
    out.timestamp = std::chrono::nanoseconds{0};
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        out.timestamp = std::chrono::seconds{ts.tv_sec} + std::chrono::nanoseconds{ts.tv_nsec};
      }
    }
    ++stats_.frames_received;
    return true;
  }
}

}  // namespace afsd::can
