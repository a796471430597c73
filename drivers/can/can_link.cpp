#include "drivers/can/can_link.hpp"

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "drivers/can/can_bus.hpp"

namespace afsd::can {

namespace {

constexpr std::size_t align4(std::size_t n) { return (n + 3) & ~std::size_t{3}; }

template <typename T>
T read_at(std::span<const std::uint8_t> bytes, std::size_t offset) {
  T value{};
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

// Calls `each(type, payload)` for every routing attribute in `bytes`; a cut-short one throws.
template <typename Each>
void for_each_attribute(std::span<const std::uint8_t> bytes, Each&& each) {
  std::size_t at = 0;
  while (at + sizeof(rtattr) <= bytes.size()) {
    const auto a = read_at<rtattr>(bytes, at);
    if (a.rta_len < sizeof(rtattr) || at + a.rta_len > bytes.size())
      throw CanError("rtnetlink: attribute " + std::to_string(a.rta_type) + " is cut short");
    each(static_cast<std::uint16_t>(a.rta_type & NLA_TYPE_MASK),
         bytes.subspan(at + sizeof(rtattr), a.rta_len - sizeof(rtattr)));
    at += align4(a.rta_len);
  }
}

void parse_can_data(std::span<const std::uint8_t> data, CanLink& link) {
  for_each_attribute(data, [&](std::uint16_t type, std::span<const std::uint8_t> payload) {
    if (type == IFLA_CAN_BITTIMING && payload.size() >= sizeof(can_bittiming)) {
      link.bitrate_bit_s = read_at<can_bittiming>(payload, 0).bitrate;
    } else if (type == IFLA_CAN_STATE && payload.size() >= sizeof(std::uint32_t)) {
      link.state = read_at<std::uint32_t>(payload, 0);
    }
  });
}

}  // namespace

const char* can_state_text(std::uint32_t state) {
  switch (state) {
    case CAN_STATE_ERROR_ACTIVE: return "error-active";
    case CAN_STATE_ERROR_WARNING: return "error-warning";
    case CAN_STATE_ERROR_PASSIVE: return "error-passive";
    case CAN_STATE_BUS_OFF: return "bus-off";
    case CAN_STATE_STOPPED: return "stopped";
    case CAN_STATE_SLEEPING: return "sleeping";
    default: return "unknown";
  }
}

CanLink parse_can_link(std::span<const std::uint8_t> reply) {
  CanLink link;
  std::size_t at = 0;
  while (at + sizeof(nlmsghdr) <= reply.size()) {
    const auto h = read_at<nlmsghdr>(reply, at);
    if (h.nlmsg_len < sizeof(nlmsghdr) || at + h.nlmsg_len > reply.size())
      throw CanError("rtnetlink: message cut short");
    const auto body = reply.subspan(at + sizeof(nlmsghdr), h.nlmsg_len - sizeof(nlmsghdr));
    if (h.nlmsg_type == NLMSG_ERROR && body.size() >= sizeof(nlmsgerr)) {
      const int error = -read_at<nlmsgerr>(body, 0).error;
      if (error != 0) throw CanError(std::string("rtnetlink: ") + std::strerror(error));
    } else if (h.nlmsg_type == RTM_NEWLINK && body.size() >= sizeof(ifinfomsg)) {
      for_each_attribute(body.subspan(align4(sizeof(ifinfomsg))),
                         [&](std::uint16_t type, std::span<const std::uint8_t> payload) {
                           if (type != IFLA_LINKINFO) return;
                           for_each_attribute(payload, [&](std::uint16_t info, std::span<const std::uint8_t> value) {
                             if (info == IFLA_INFO_KIND) {
                               link.kind.assign(reinterpret_cast<const char*>(value.data()),
                                                strnlen(reinterpret_cast<const char*>(value.data()), value.size()));
                             } else if (info == IFLA_INFO_DATA) {
                               parse_can_data(value, link);
                             }
                           });
                         });
    }
    at += align4(h.nlmsg_len);
  }
  return link;
}

CanLink read_can_link(const std::string& interface) {
  const unsigned index = if_nametoindex(interface.c_str());
  if (index == 0) throw CanError("CAN interface " + interface + ": " + std::strerror(errno));
  const int fd = socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) throw CanError(std::string("rtnetlink socket: ") + std::strerror(errno));
  struct Request {
    nlmsghdr header;
    ifinfomsg link;
  } request{};
  request.header.nlmsg_len = sizeof(Request);
  request.header.nlmsg_type = RTM_GETLINK;
  request.header.nlmsg_flags = NLM_F_REQUEST;
  request.header.nlmsg_seq = 1;
  request.link.ifi_family = AF_UNSPEC;
  request.link.ifi_index = static_cast<int>(index);
  const timeval timeout{1, 0};  // the kernel answers at once; this only bounds a broken one
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  std::array<std::uint8_t, 16384> reply{};
  ssize_t received = -1;
  if (send(fd, &request, sizeof(request), 0) == static_cast<ssize_t>(sizeof(request))) {
    received = recv(fd, reply.data(), reply.size(), 0);
  }
  const int error = errno;
  close(fd);
  if (received < 0) throw CanError("rtnetlink RTM_GETLINK " + interface + ": " + std::strerror(error));
  return parse_can_link(std::span(reply.data(), static_cast<std::size_t>(received)));
}

std::string bitrate_mismatch(const CanLink& link, const std::string& interface, long bitrate_kbit_s) {
  if (!link.bitrate_bit_s || static_cast<long>(*link.bitrate_bit_s) == bitrate_kbit_s * 1000) return "";
  return "CAN interface " + interface + " runs at " + std::to_string(*link.bitrate_bit_s) +
         " bit/s, can.bitrate_kbit_s is " + std::to_string(bitrate_kbit_s) + " (" +
         std::to_string(bitrate_kbit_s * 1000) + " bit/s): set one to the other (ip link set " + interface +
         " type can bitrate " + std::to_string(bitrate_kbit_s * 1000) +
         ", or the .network file) before the drives boot";
}

}  // namespace afsd::can
