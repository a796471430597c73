// rt::OverwriteRing: keeps the newest records, and a snapshot taken while the writer runs holds
// only whole records, consecutive and in order.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "daemon/rt/overwrite_ring.hpp"

namespace {

struct Record {
  std::uint64_t n = 0;
  std::uint64_t check = 0;  // ~n: a torn copy shows as a mismatch
  char padding[48] = {};
};

TEST(OverwriteRing, KeepsTheNewestRecordsOldestFirst) {
  afsd::rt::OverwriteRing<Record> ring(8);
  std::vector<Record> out;
  EXPECT_EQ(ring.snapshot(out), 0u);
  for (std::uint64_t n = 0; n < 5; ++n) ring.push({n, ~n, {}});
  ASSERT_EQ(ring.snapshot(out), 5u);
  EXPECT_EQ(out.front().n, 0u);
  EXPECT_EQ(out.back().n, 4u);
  for (std::uint64_t n = 5; n < 21; ++n) ring.push({n, ~n, {}});
  out.clear();
  ASSERT_EQ(ring.snapshot(out), 8u);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].n, 13 + i);
  EXPECT_EQ(ring.written(), 21u);
}

TEST(OverwriteRing, SnapshotWhileWritingHoldsOnlyWholeConsecutiveRecords) {
  afsd::rt::OverwriteRing<Record> ring(64);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::uint64_t n = 0; !stop.load(std::memory_order_relaxed); ++n) ring.push({n, ~n, {}});
  });
  while (ring.written() < 1000) std::this_thread::yield();  // the writer is running, and wrapping
  std::size_t copies_with_records = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<Record> out;
    ring.snapshot(out);
    if (out.empty()) continue;
    ++copies_with_records;
    for (std::size_t k = 0; k < out.size(); ++k) {
      ASSERT_EQ(out[k].check, ~out[k].n) << "torn record in copy " << i;
      if (k > 0) {
        ASSERT_EQ(out[k].n, out[k - 1].n + 1) << "gap or disorder in copy " << i;
      }
    }
  }
  stop = true;
  writer.join();
  EXPECT_GT(copies_with_records, 0u);  // a copy the writer lapped entirely is empty, rightly
}

}  // namespace
