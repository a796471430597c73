// The loop's hand-off queue: FIFO order, refusal when full (never blocking), wrap-around, and a
// producer and a consumer on two threads losing or reordering nothing.
#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "daemon/rt/spsc_queue.hpp"
#include "dds/samples.hpp"

namespace afsd {
namespace {

using rt::SpscQueue;

TEST(SpscQueue, PopsInPushOrderAndReportsEmpty) {
  SpscQueue<int, 8> q;
  int out = -1;
  EXPECT_FALSE(q.try_pop(out));
  for (int i = 1; i <= 5; ++i) EXPECT_TRUE(q.try_push(i));
  EXPECT_EQ(q.size_approx(), 5U);
  for (int i = 1; i <= 5; ++i) {
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(q.try_pop(out));
}

TEST(SpscQueue, RefusesWhenFullAndAcceptsAgainAfterAPop) {
  SpscQueue<int, 4> q;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(99));
  int out = -1;
  ASSERT_TRUE(q.try_pop(out));
  EXPECT_EQ(out, 0);
  EXPECT_TRUE(q.try_push(4));
  for (int expected = 1; expected <= 4; ++expected) {
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, expected);
  }
}

TEST(SpscQueue, WrapsAroundManyTimes) {
  SpscQueue<std::uint64_t, 4> q;
  std::uint64_t out = 0;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(q.try_push(i));
    ASSERT_TRUE(q.try_push(i + 1000000));
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, i);
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, i + 1000000);
  }
}

TEST(SpscQueue, CarriesWholeSamplesIntact) {
  SpscQueue<dds::AlarmSample, 2> q;
  dds::AlarmSample in;
  in.alarm_id = 7;
  in.message.set("screw torque above 80 % for 0.5 s");
  ASSERT_TRUE(q.try_push(in));
  dds::AlarmSample out;
  ASSERT_TRUE(q.try_pop(out));
  EXPECT_EQ(out.alarm_id, 7U);
  EXPECT_EQ(out.message.view(), "screw torque above 80 % for 0.5 s");
}

TEST(FixedText, CutsAtItsBoundAndTakesEmptyText) {
  dds::FixedText<4> text;
  text.set("AL006 overload");
  EXPECT_EQ(text.view(), "AL00");
  text.set(std::string_view{});
  EXPECT_EQ(text.view(), "");
}

TEST(FixedText, FormatsAndCutsAtItsBound) {
  dds::FixedText<16> text;
  text.format("AL%03d at %.1f rpm", 6, 42.31);
  EXPECT_EQ(text.view(), "AL006 at 42.3 rp");
  text.format("%s", "");
  EXPECT_EQ(text.view(), "");
}

TEST(SpscQueue, TwoThreadsLoseAndReorderNothing) {
  constexpr std::uint64_t kCount = 200000;
  SpscQueue<std::uint64_t, 64> q;
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kCount; ++i) {
      while (!q.try_push(i)) {
        ++refused;
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 1;
  std::uint64_t value = 0;
  while (expected <= kCount) {
    if (!q.try_pop(value)) {
      std::this_thread::yield();
      continue;
    }
    ASSERT_EQ(value, expected);
    ++expected;
  }
  producer.join();
  EXPECT_FALSE(q.try_pop(value));
}

}  // namespace
}  // namespace afsd
