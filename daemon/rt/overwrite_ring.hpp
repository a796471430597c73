// Single-writer ring that keeps the newest `capacity` records and overwrites the oldest: the flight
// recorder's history of the loop (daemon/recorder/flight_recorder.hpp). The storage is allocated
// once, at construction; push() then never allocates, locks or waits. Another thread copies the
// ring out with snapshot() while the writer keeps writing: records the writer may have overwritten
// during the copy are dropped from it, so the copy holds only records that were complete.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace afsd::rt {

template <typename T>
class OverwriteRing {
  static_assert(std::is_trivially_copyable_v<T>, "OverwriteRing holds trivially copyable records only");

 public:
  // Setup time: allocates the storage, one slot more than `capacity`: the slot the writer may be
  // filling during a snapshot. Throws std::invalid_argument for a capacity of 0.
  explicit OverwriteRing(std::size_t capacity) : slots_(capacity + 1) {
    if (capacity == 0) throw std::invalid_argument("OverwriteRing: capacity 0");
  }

  std::size_t capacity() const noexcept { return slots_.size() - 1; }
  // Records pushed since construction (the ring holds the last min(written, capacity)).
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_acquire); }

  // Writer thread only. Wait-free.
  void push(const T& record) noexcept {
    const std::uint64_t n = written_.load(std::memory_order_relaxed);
    std::memcpy(static_cast<void*>(&slots_[n % slots_.size()]), &record, sizeof(T));
    written_.store(n + 1, std::memory_order_release);
  }

  // Any other thread: appends the records still held, oldest first, to `out` (allocates there).
  // Returns the number appended. As in rt::Seqlock, the copy is plain memory under fences; a record
  // the writer reached during the copy is discarded by the index check after it.
  std::size_t snapshot(std::vector<T>& out) const {
    const std::uint64_t end = written_.load(std::memory_order_acquire);
    const std::uint64_t begin = end > capacity() ? end - capacity() : 0;
    const std::size_t first_out = out.size();
    out.resize(first_out + static_cast<std::size_t>(end - begin));
    for (std::uint64_t i = begin; i < end; ++i) {
      std::memcpy(static_cast<void*>(&out[first_out + static_cast<std::size_t>(i - begin)]), &slots_[i % slots_.size()],
                  sizeof(T));
    }
    std::atomic_thread_fence(std::memory_order_acquire);
    // Record i is intact unless the writer reached record i + slots (in its slot), and it may be
    // writing record `after` at this moment: records below after + 1 - slots may be torn. Without
    // a write during the copy that is below `begin`: the copy holds `capacity` records.
    const std::uint64_t after = written_.load(std::memory_order_relaxed);
    const std::uint64_t valid_from = after + 1 > slots_.size() ? after + 1 - slots_.size() : 0;
    if (valid_from > begin) {
      const std::size_t torn = static_cast<std::size_t>(std::min(valid_from, end) - begin);
      out.erase(out.begin() + static_cast<std::ptrdiff_t>(first_out),
                out.begin() + static_cast<std::ptrdiff_t>(first_out + torn));
    }
    return out.size() - first_out;
  }

 private:
  std::vector<T> slots_;
  std::atomic<std::uint64_t> written_{0};
};

}  // namespace afsd::rt
