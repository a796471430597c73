#include "drivers/can/can_link.hpp"

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <vector>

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
    } else if (type == IFLA_CAN_BERR_COUNTER && payload.size() >= sizeof(can_berr_counter)) {
      const auto counter = read_at<can_berr_counter>(payload, 0);
      link.error_counters = ErrorCounters{true, counter.txerr, counter.rxerr};
    }
  });
}

// One rtnetlink request on a socket of its own and the kernel's answer (within a second). Throws CanError naming `what`
// on a socket error.
std::vector<std::uint8_t> netlink_exchange(std::span<const std::uint8_t> request, const std::string& what) {
  const int fd = socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) throw CanError(std::string("rtnetlink socket: ") + std::strerror(errno));
  const timeval timeout{1, 0};  // the kernel answers at once; this only bounds a broken one
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  std::vector<std::uint8_t> reply(16384);
  ssize_t received = -1;
  if (send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
    received = recv(fd, reply.data(), reply.size(), 0);
  }
  const int error = errno;
  close(fd);
  if (received < 0) throw CanError("rtnetlink " + what + ": " + std::strerror(error));
  reply.resize(static_cast<std::size_t>(received));
  return reply;
}

// An RTM_NEWLINK request for interface `index`, built attribute by attribute.
class LinkRequest {
 public:
  LinkRequest(int index, unsigned flags, unsigned change) {
    nlmsghdr header{};
    header.nlmsg_type = RTM_NEWLINK;
    header.nlmsg_flags = NLM_F_REQUEST | NLM_F_ACK;
    header.nlmsg_seq = 1;
    append(&header, sizeof header);
    ifinfomsg link{};
    link.ifi_family = AF_UNSPEC;
    link.ifi_index = index;
    link.ifi_flags = flags;
    link.ifi_change = change;
    append(&link, sizeof link);
  }
  // Opens a nested attribute; close() it with the offset returned.
  std::size_t open(std::uint16_t type) {
    const std::size_t at = bytes_.size();
    rtattr a{};
    a.rta_type = type;
    append(&a, sizeof a);
    return at;
  }
  void close(std::size_t at) {
    const auto length = static_cast<std::uint16_t>(bytes_.size() - at);
    std::memcpy(bytes_.data() + at + offsetof(rtattr, rta_len), &length, sizeof length);
  }
  void attribute(std::uint16_t type, const void* data, std::size_t size) {
    const std::size_t at = open(type);
    append(data, size);
    close(at);
  }
  std::span<const std::uint8_t> bytes() {
    const auto length = static_cast<std::uint32_t>(bytes_.size());
    std::memcpy(bytes_.data() + offsetof(nlmsghdr, nlmsg_len), &length, sizeof length);
    return bytes_;
  }

 private:
  void append(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
    bytes_.resize(align4(bytes_.size()));
  }
  std::vector<std::uint8_t> bytes_;
};

// Sends `request` and reads the kernel's acknowledgement; its refusal throws, naming what was asked.
void send_link_request(LinkRequest& request, const std::string& interface, const std::string& what) {
  try {
    parse_can_link(netlink_exchange(request.bytes(), what + " " + interface));
  } catch (const CanError& e) {
    throw CanError("CAN interface " + interface + ": " + what + " refused: " + e.what());
  }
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
  const std::vector<std::uint8_t> reply = netlink_exchange(
      std::span(reinterpret_cast<const std::uint8_t*>(&request), sizeof request), "RTM_GETLINK " + interface);
  return parse_can_link(reply);
}

std::string restart_can_link(const std::string& interface, const CanLink& link) {
  const unsigned index = if_nametoindex(interface.c_str());
  if (index == 0) throw CanError("CAN interface " + interface + ": " + std::strerror(errno));
  if (link.kind == "can") {
    LinkRequest request(static_cast<int>(index), 0, 0);
    const std::size_t info = request.open(IFLA_LINKINFO);
    request.attribute(IFLA_INFO_KIND, "can", 3);
    const std::size_t data = request.open(IFLA_INFO_DATA);
    const std::uint32_t restart = 1;
    request.attribute(IFLA_CAN_RESTART, &restart, sizeof restart);
    request.close(data);
    request.close(info);
    send_link_request(request, interface, "IFLA_CAN_RESTART");
    return "IFLA_CAN_RESTART";
  }
  LinkRequest down(static_cast<int>(index), 0, IFF_UP);
  send_link_request(down, interface, "link down");
  LinkRequest up(static_cast<int>(index), IFF_UP, IFF_UP);
  send_link_request(up, interface, "link up");
  return "link down/up";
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
