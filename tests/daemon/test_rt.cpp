// Real-time primitives: latency statistics, the absolute-time cycle timer's overrun accounting, the
// seqlock hand-off under a concurrent writer, and large blocks kept apart from the malloc arenas.
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "daemon/rt/cycle_timer.hpp"
#include "daemon/rt/latency_stats.hpp"
#include "daemon/rt/realtime_setup.hpp"
#include "daemon/rt/seqlock.hpp"
#include "daemon/rt/triple_buffer.hpp"

namespace afsd::rt {
namespace {

TEST(LatencyHistogram, SummaryByHand) {
  LatencyHistogram h;
  for (std::int64_t i = 1; i <= 100; ++i) h.record(i * 1000);  // 1..100 us
  const LatencySummary s = h.summary();
  EXPECT_EQ(s.samples, 100u);
  EXPECT_DOUBLE_EQ(s.min_us, 1.0);
  EXPECT_DOUBLE_EQ(s.max_us, 100.0);
  EXPECT_DOUBLE_EQ(s.mean_us, 50.5);
  EXPECT_NEAR(s.p99_us, 100.0, 1.0);  // bin upper edge
}

TEST(LatencyHistogram, OverflowKeepsTheExactMax) {
  LatencyHistogram h;
  for (int i = 0; i < 98; ++i) h.record(2000);
  h.record(20'000'000);  // 20 ms, beyond the bins
  h.record(30'000'000);
  const LatencySummary s = h.summary();
  EXPECT_DOUBLE_EQ(s.max_us, 30000.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 30000.0);
  EXPECT_NEAR(h.percentile_us(0.5), 3.0, 1e-9);
}

TEST(LatencyHistogram, NegativeIsClampedAndEmptyIsZero) {
  LatencyHistogram h;
  EXPECT_EQ(h.summary().samples, 0u);
  h.record(-5);
  EXPECT_DOUBLE_EQ(h.summary().min_us, 0.0);
}

TEST(CycleTimer, OverrunsAreCountedAndSkipped) {
  CycleTimer timer(1'000'000);  // 1 ms
  timer.start(0);
  // A cycle that ends 3.5 ms after start missed the deadlines at 1, 2 and 3 ms.
  timer.end_of_cycle(3'500'000);
  EXPECT_EQ(timer.overruns(), 3u);
  timer.end_of_cycle(3'600'000);  // before the next deadline (4 ms): no overrun
  EXPECT_EQ(timer.overruns(), 3u);
}

TEST(CycleTimer, WaitsOnAnAbsoluteSchedule) {
  CycleTimer timer(2'000'000);
  const std::int64_t t0 = monotonic_ns();
  timer.start(t0);
  // No end_of_cycle(): a loaded machine may wake late, but the deadlines stay on the grid.
  for (std::int64_t i = 1; i <= 5; ++i) {
    const std::int64_t woke_ns = timer.wait();
    EXPECT_EQ(timer.scheduled_ns(), t0 + i * 2'000'000);
    EXPECT_GE(woke_ns, timer.scheduled_ns());  // the time it woke: never before the deadline
    EXPECT_LE(woke_ns, monotonic_ns());
  }
  EXPECT_GE(monotonic_ns(), t0 + 10'000'000);
}

struct Pair {
  long a;
  long b;  // always -a
};

// glibc's default threshold slides up past every mapped block freed, so a block of that size would
// come from an arena next time, where, with memory locked, it stays resident once freed.
TEST(RealtimeSetup, LargeBlocksStayMappedApartAfterALargerOneWasFreed) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer has an allocator of its own";
#endif
  ASSERT_TRUE(map_large_blocks_apart());
  auto* larger = static_cast<volatile char*>(std::malloc(8u << 20));
  ASSERT_NE(larger, nullptr);
  larger[0] = 1;
  std::free(const_cast<char*>(larger));
  const std::size_t mapped_before = mallinfo2().hblkhd;
  auto* block = static_cast<volatile char*>(std::malloc(1u << 20));
  ASSERT_NE(block, nullptr);
  block[0] = 1;
  const std::size_t mapped_with_block = mallinfo2().hblkhd;
  std::free(const_cast<char*>(block));
  EXPECT_GE(mapped_with_block - mapped_before, std::size_t{1} << 20);  // a mapping of its own ...
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before);                        // ... unmapped when freed
}

TEST(Seqlock, ReadersNeverSeeATornValue) {
  Seqlock<Pair> lock;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long i = 1; i <= 200000; ++i) lock.store({i, -i});
    done = true;
  });
  long torn = 0;
  long last = 0;
  while (!done) {
    const Pair p = lock.load();
    torn += p.a != -p.b;
    EXPECT_GE(p.a, last);
    last = p.a;
  }
  writer.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(lock.load().a, 200000);
  EXPECT_EQ(lock.version(), 400000u);
}

}  // namespace
}  // namespace afsd::rt

namespace afsd::rt {
namespace {

TEST(TripleBuffer, ReaderGetsEachNewestValueOnceAndNeverATornOne) {
  TripleBuffer<Pair> buffer({0, 0});
  Pair out{};
  EXPECT_FALSE(buffer.take(out));
  buffer.publish({1, -1});
  buffer.publish({2, -2});
  ASSERT_TRUE(buffer.take(out));
  EXPECT_EQ(out.a, 2);  // newest wins
  EXPECT_FALSE(buffer.take(out));

  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long i = 3; i <= 200000; ++i) buffer.publish({i, -i});
    done = true;
  });
  long last = 2;
  long torn = 0;
  while (!done) {
    if (buffer.take(out)) {
      torn += out.a != -out.b;
      EXPECT_GT(out.a, last);
      last = out.a;
    }
  }
  writer.join();
  if (buffer.take(out)) last = out.a;
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(last, 200000);
}

}  // namespace
}  // namespace afsd::rt
