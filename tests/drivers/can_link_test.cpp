// The rtnetlink reading of a CAN interface (drivers/can/can_link.hpp): kernel answers built with the
// kernel's own structures, parsed; the bit-rate check on both; and one real RTM_GETLINK on this
// machine's loopback (no CAN here: the HIL tests ask vcan0 inside User-Mode Linux).
#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>

#include <cstring>
#include <vector>

#include "drivers/can/can_bus.hpp"
#include "drivers/can/can_link.hpp"

using namespace afsd;

namespace {

// A netlink message built as the kernel lays one out: header, body, 4-byte aligned attributes.
class Reply {
 public:
  explicit Reply(std::uint16_t type) {
    append(nlmsghdr{0, type, 0, 1, 0});
    if (type == RTM_NEWLINK) append(ifinfomsg{});
  }
  template <typename T>
  void append(const T& value) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
    pad();
  }
  // Opens a (nested) attribute; close() writes its length.
  std::size_t open(std::uint16_t type) {
    const std::size_t at = bytes_.size();
    append(rtattr{0, type});
    return at;
  }
  void close(std::size_t at) {
    const auto length = static_cast<unsigned short>(bytes_.size() - at);
    std::memcpy(bytes_.data() + at, &length, sizeof(length));
  }
  void string(std::uint16_t type, const char* text) {
    const std::size_t at = open(type);
    bytes_.insert(bytes_.end(), text, text + std::strlen(text) + 1);
    const auto length = static_cast<unsigned short>(bytes_.size() - at);
    std::memcpy(bytes_.data() + at, &length, sizeof(length));
    pad();
  }
  template <typename T>
  void attribute(std::uint16_t type, const T& value) {
    const std::size_t at = open(type);
    append(value);
    close(at);
  }
  std::vector<std::uint8_t> done() {
    const auto length = static_cast<std::uint32_t>(bytes_.size());
    std::memcpy(bytes_.data(), &length, sizeof(length));
    return bytes_;
  }

 private:
  void pad() { bytes_.resize((bytes_.size() + 3) & ~std::size_t{3}); }
  std::vector<std::uint8_t> bytes_;
};

std::vector<std::uint8_t> link_reply(const char* kind, std::optional<std::uint32_t> bitrate,
                                     std::optional<std::uint32_t> state,
                                     std::optional<can_berr_counter> counters = std::nullopt) {
  Reply r(RTM_NEWLINK);
  r.string(IFLA_IFNAME, "can0");
  const std::size_t info = r.open(IFLA_LINKINFO);
  r.string(IFLA_INFO_KIND, kind);
  if (bitrate || state) {
    const std::size_t data = r.open(IFLA_INFO_DATA);
    if (bitrate) {
      can_bittiming timing{};
      timing.bitrate = *bitrate;
      timing.sample_point = 875;
      r.attribute(IFLA_CAN_BITTIMING, timing);
    }
    if (state) r.attribute(IFLA_CAN_STATE, *state);
    if (counters) r.attribute(IFLA_CAN_BERR_COUNTER, *counters);
    r.close(data);
  }
  r.close(info);
  return r.done();
}

}  // namespace

TEST(CanLink, ControllerBitRateAndStateAreRead) {
  const can::CanLink link = can::parse_can_link(link_reply("can", 500000, CAN_STATE_ERROR_PASSIVE));
  EXPECT_EQ(link.kind, "can");
  EXPECT_EQ(link.bitrate_bit_s, 500000u);
  ASSERT_TRUE(link.state.has_value());
  EXPECT_STREQ(can::can_state_text(*link.state), "error-passive");
}

TEST(CanLink, BitRateOtherThanTheConfigsIsAMismatchNamingBoth) {
  const can::CanLink link = can::parse_can_link(link_reply("can", 500000, CAN_STATE_ERROR_ACTIVE));
  const std::string why = can::bitrate_mismatch(link, "can0", 1000);
  EXPECT_NE(why.find("can0 runs at 500000 bit/s"), std::string::npos) << why;
  EXPECT_NE(why.find("can.bitrate_kbit_s is 1000"), std::string::npos) << why;
  EXPECT_EQ(can::bitrate_mismatch(link, "can0", 500), "");
}

TEST(CanLink, VcanHasNoBitTimingAndNothingToCompare) {
  const can::CanLink link = can::parse_can_link(link_reply("vcan", std::nullopt, std::nullopt));
  EXPECT_EQ(link.kind, "vcan");
  EXPECT_FALSE(link.bitrate_bit_s.has_value());
  EXPECT_FALSE(link.state.has_value());
  EXPECT_EQ(can::bitrate_mismatch(link, "vcan0", 1000), "");
}

TEST(CanLink, NetlinkErrorAndCutShortMessagesThrow) {
  Reply error(NLMSG_ERROR);
  error.append(nlmsgerr{-19, nlmsghdr{}});  // ENODEV
  EXPECT_THROW(can::parse_can_link(error.done()), can::CanError);
  std::vector<std::uint8_t> cut = link_reply("can", 500000, std::nullopt);
  cut.resize(cut.size() - 8);
  EXPECT_THROW(can::parse_can_link(cut), can::CanError);
}

// A real RTM_GETLINK: the loopback is no CAN link (no kind, no bit timing); a missing interface is
// named in the error.
TEST(CanLink, KernelAnswersForLoopbackAndRefusesAMissingInterface) {
  const can::CanLink lo = can::read_can_link("lo");
  EXPECT_EQ(lo.kind, "");
  EXPECT_FALSE(lo.bitrate_bit_s.has_value());
  try {
    can::read_can_link("nocan7");
    FAIL() << "no error for a missing interface";
  } catch (const can::CanError& e) {
    EXPECT_NE(std::string(e.what()).find("nocan7"), std::string::npos) << e.what();
  }
}

// IFLA_CAN_BERR_COUNTER: the controller's TEC and REC, as `ip -details -statistics link` shows them.
TEST(CanLink, ControllerErrorCountersAreRead) {
  const can::CanLink link =
      can::parse_can_link(link_reply("can", 1000000, CAN_STATE_ERROR_WARNING, can_berr_counter{97, 12}));
  ASSERT_TRUE(link.error_counters.known);
  EXPECT_EQ(link.error_counters.tx, 97);
  EXPECT_EQ(link.error_counters.rx, 12);
  EXPECT_FALSE(can::parse_can_link(link_reply("vcan", std::nullopt, std::nullopt)).error_counters.known);
}

// The restart asks the kernel about the interface first; one that does not exist is named (the
// restart itself, of vcan0, is the HIL test vcan.Commissioning.BusOffRestartByTheDaemon).
TEST(CanLink, RestartOfAMissingInterfaceIsRefusedNamingIt) {
  try {
    can::restart_can_link("nocan7", can::CanLink{"can", std::nullopt, std::nullopt, {}});
    FAIL() << "no error for a missing interface";
  } catch (const can::CanError& e) {
    EXPECT_NE(std::string(e.what()).find("nocan7"), std::string::npos) << e.what();
  }
}

// An error frame's counters: TEC in data[6], REC in data[7] with CAN_ERR_CNT or CAN_ERR_CRTL, zeros
// after a restart, none from other classes.
TEST(ErrorFrames, CarryTheControllersErrorCounters) {
  std::array<std::uint8_t, 8> data{};
  data[1] = CAN_ERR_CRTL_TX_WARNING;
  data[6] = 97;
  data[7] = 12;
  const auto warning = can::error_counters_of(CAN_ERR_CRTL | CAN_ERR_CNT, data);
  ASSERT_TRUE(warning.has_value());
  EXPECT_TRUE(warning->known);
  EXPECT_EQ(warning->tx, 97);
  EXPECT_EQ(warning->rx, 12);
  EXPECT_EQ(can::error_counters_of(CAN_ERR_CNT, data)->tx, 97);
  EXPECT_EQ(can::error_counters_of(CAN_ERR_RESTARTED, std::array<std::uint8_t, 8>{})->tx, 0);
  EXPECT_FALSE(can::error_counters_of(CAN_ERR_BUSERROR, data).has_value());
}
