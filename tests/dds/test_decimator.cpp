// Telemetry decimation on synthetic time: the average rate is exact whatever the caller's jitter,
// and a stall does not produce a burst.
#include <gtest/gtest.h>

#include "daemon/dds/decimator.hpp"

namespace afsd::dds {
namespace {

constexpr std::int64_t kMs = 1000000;

int count_dues(Decimator& d, std::int64_t from_ns, std::int64_t to_ns, std::int64_t step_ns) {
  int dues = 0;
  for (std::int64_t t = from_ns; t < to_ns; t += step_ns) dues += d.due(t) ? 1 : 0;
  return dues;
}

TEST(Decimator, LoopAt500HzGives50HzTelemetry) {
  Decimator d(50.0);
  EXPECT_EQ(d.period_ns(), 20 * kMs);
  EXPECT_EQ(count_dues(d, 0, 1000 * kMs, 2 * kMs), 50);
}

TEST(Decimator, CallerPeriodNotADivisorStillGivesTheExactRate) {
  Decimator d(50.0);
  // 3 ms does not divide 20 ms: dues land on the first call past each 20 ms mark, no drift.
  EXPECT_EQ(count_dues(d, 0, 3000 * kMs, 3 * kMs), 150);
}

TEST(Decimator, FirstCallIsDueThenWaitsAPeriod) {
  Decimator d(10.0);
  EXPECT_TRUE(d.due(5 * kMs));
  EXPECT_FALSE(d.due(5 * kMs));
  EXPECT_FALSE(d.due(104 * kMs));
  EXPECT_TRUE(d.due(105 * kMs));
}

TEST(Decimator, StallRestartsTheGridInsteadOfBursting) {
  Decimator d(100.0);
  EXPECT_TRUE(d.due(0));
  // Nothing called for a second, then calls every millisecond: one due now, the next 10 ms later.
  EXPECT_TRUE(d.due(1000 * kMs));
  EXPECT_EQ(count_dues(d, 1001 * kMs, 1010 * kMs, kMs), 0);
  EXPECT_TRUE(d.due(1010 * kMs));
}

}  // namespace
}  // namespace afsd::dds
