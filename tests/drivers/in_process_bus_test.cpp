#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "drivers/can/in_process_bus.hpp"

using namespace afsd::can;

namespace {
Frame frame(std::uint32_t id, std::uint8_t b0 = 0) {
  Frame f;
  f.id = id;
  f.len = 1;
  f.data[0] = b0;
  return f;
}
}  // namespace

TEST(InProcessBus, DeliversToEveryOtherEndpointInSendOrder) {
  InProcessBus bus;
  auto a = bus.open(), b = bus.open(), c = bus.open();
  ASSERT_EQ(a->send(frame(0x181, 1)), SendStatus::kOk);
  ASSERT_EQ(b->send(frame(0x182, 2)), SendStatus::kOk);
  ASSERT_EQ(a->send(frame(0x183, 3)), SendStatus::kOk);
  Frame f;
  for (std::uint32_t id : {0x181u, 0x182u, 0x183u}) {
    ASSERT_TRUE(c->receive(f));
    EXPECT_EQ(f.id, id);
  }
  EXPECT_FALSE(c->receive(f));
  ASSERT_TRUE(b->receive(f));  // b sees a's frames, not its own
  EXPECT_EQ(f.id, 0x181u);
  ASSERT_TRUE(b->receive(f));
  EXPECT_EQ(f.id, 0x183u);
  EXPECT_FALSE(b->receive(f));
  ASSERT_TRUE(a->receive(f));
  EXPECT_EQ(f.id, 0x182u);
  EXPECT_GT(f.timestamp.count(), 0);
}

TEST(InProcessBus, FiltersPerEndpoint) {
  InProcessBus bus;
  auto a = bus.open(), b = bus.open();
  const Filter only_heartbeats[] = {{0x700, 0x780}};
  b->set_filters(only_heartbeats);
  a->send(frame(0x181));
  a->send(frame(0x705));
  Frame f;
  ASSERT_TRUE(b->receive(f));
  EXPECT_EQ(f.id, 0x705u);
  EXPECT_FALSE(b->receive(f));
}

TEST(InProcessBus, AnInvertedFilterPassesEverythingElse) {
  InProcessBus bus;
  auto a = bus.open(), b = bus.open();
  const Filter not_node_2[] = {{0x002, 0x07F, true}};  // every frame of node 2 and to node 2 dropped
  b->set_filters(not_node_2);
  for (std::uint32_t id : {0x182u, 0x702u, 0x602u, 0x181u, 0x080u, 0x000u, 0x77Fu}) a->send(frame(id));
  Frame f;
  for (std::uint32_t id : {0x181u, 0x080u, 0x000u, 0x77Fu}) {
    ASSERT_TRUE(b->receive(f));
    EXPECT_EQ(f.id, id);
  }
  EXPECT_FALSE(b->receive(f));
}

TEST(InProcessBus, FullQueueDropsAndCountsOverflow) {
  InProcessBus bus({2, 4});
  auto a = bus.open(), b = bus.open();
  for (int i = 0; i < 6; ++i) a->send(frame(0x100 + i));
  Frame f;
  int got = 0;
  while (b->receive(f)) ++got;
  EXPECT_EQ(got, 4);
  EXPECT_EQ(b->statistics().receive_overflows, 2u);
  EXPECT_THROW(bus.open(), CanError);
}

TEST(InProcessBus, BusOffBlocksSendingAndRecoveryIsCounted) {
  InProcessBus bus;
  auto a = bus.open(), b = bus.open();
  bus.set_state(BusState::kBusOff);
  EXPECT_EQ(a->send(frame(0x80)), SendStatus::kBusOff);
  EXPECT_EQ(b->state(), BusState::kBusOff);
  bus.set_state(BusState::kErrorActive);
  EXPECT_EQ(a->send(frame(0x80)), SendStatus::kOk);
  EXPECT_EQ(a->statistics().bus_off_events, 1u);
  EXPECT_EQ(a->statistics().recoveries, 1u);
}

TEST(InProcessBus, TwoThreadsExchangeWithoutLoss) {
  InProcessBus bus({2, 1024});
  auto a = bus.open(), b = bus.open();
  constexpr int kFrames = 100000;
  std::atomic<int> received{0};
  std::thread sender([&] {
    for (int i = 0; i < kFrames;) {
      Frame f = frame(0x200);
      f.len = 4;
      std::memcpy(f.data.data(), &i, 4);
      // Pace by the receiver's backlog so the ring never overflows.
      if (i - received.load() < 1000 && a->send(f) == SendStatus::kOk) ++i;
    }
  });
  int expected = 0;
  Frame f;
  while (expected < kFrames) {
    if (!b->receive(f)) continue;
    int v = 0;
    std::memcpy(&v, f.data.data(), 4);
    if (v != expected) {
      ADD_FAILURE() << "frame " << v << " arrived where " << expected << " was due";
      received.store(kFrames + 1000);  // lets the sender finish so the thread can be joined
      break;
    }
    received.store(++expected);
  }
  sender.join();
  EXPECT_EQ(b->statistics().receive_overflows, 0u);
}
