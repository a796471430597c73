// The CANopen master's frame tap: every frame it sends (once the bus took it) and every frame it
// receives (before it handles it) reaches each observer, in bus order; at most kMaxFrameObservers.
#include <gtest/gtest.h>

#include <vector>

#include "drivers/can/in_process_bus.hpp"
#include "drivers/canopen/master.hpp"

namespace {

using afsd::canopen::FrameDirection;

struct Tap final : afsd::canopen::FrameObserver {
  std::vector<std::pair<afsd::can::Frame, FrameDirection>> seen;
  void on_frame(const afsd::can::Frame& frame, FrameDirection direction) noexcept override {
    seen.emplace_back(frame, direction);
  }
};

struct Node final : afsd::canopen::Driver {
  using Driver::Driver;
};

TEST(FrameTap, ObserversSeeSentAndReceivedFramesInBusOrder) {
  afsd::can::InProcessBus bus;
  auto master_end = bus.open();
  auto drive_end = bus.open();
  afsd::canopen::MasterConfig config;
  config.master_node_id = 0;  // no master heartbeat: only the frames of this test
  afsd::canopen::Master master(*master_end, config);
  Node node(5);
  master.add_driver(node);
  Tap first;
  Tap second;
  master.add_frame_observer(first);
  master.add_frame_observer(second);
  Tap third;
  EXPECT_THROW(master.add_frame_observer(third), std::length_error);

  const auto now = afsd::canopen::Clock::now();
  master.boot(now);  // NMT reset communication to node 5
  drive_end->send(afsd::canopen::encode_heartbeat(5, afsd::canopen::NmtState::kBootUp));
  master.poll(now);  // receives the boot-up, starts the boot script (an SDO download)

  ASSERT_GE(first.seen.size(), 3u);
  EXPECT_EQ(first.seen[0].second, FrameDirection::kSent);
  EXPECT_EQ(first.seen[0].first.id, afsd::canopen::kNmtCobId);
  EXPECT_EQ(first.seen[0].first.data[0], 0x82);  // reset communication
  EXPECT_EQ(first.seen[1].second, FrameDirection::kReceived);
  EXPECT_EQ(first.seen[1].first.id, 0x705u);
  EXPECT_EQ(first.seen[2].second, FrameDirection::kSent);
  EXPECT_EQ(first.seen[2].first.id, 0x605u);  // SDO request to node 5 (0x1017)
  ASSERT_EQ(second.seen.size(), first.seen.size());
  for (std::size_t i = 0; i < first.seen.size(); ++i) EXPECT_EQ(second.seen[i].first.id, first.seen[i].first.id);
  EXPECT_TRUE(third.seen.empty());
}

// A frame the bus refused never went out: it is counted as a send failure, not tapped as sent.
TEST(FrameTap, AFrameTheBusRefusedIsNotTapped) {
  afsd::can::InProcessBus bus;
  auto master_end = bus.open();
  afsd::canopen::MasterConfig config;
  config.master_node_id = 0;
  afsd::canopen::Master master(*master_end, config);
  Node node(5);
  master.add_driver(node);
  Tap tap;
  master.add_frame_observer(tap);
  bus.set_state(afsd::can::BusState::kBusOff);
  master.boot(afsd::canopen::Clock::now());
  EXPECT_TRUE(tap.seen.empty());
  EXPECT_EQ(master.statistics().send_failures, 1u);
}

}  // namespace
