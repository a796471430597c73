// Single-writer seqlock for handing the latest value of a trivially copyable struct from one thread
// to any number of readers. The writer never waits; a reader retries while a write is in progress.
// Used where only the newest value matters (loop state for the DEM thread, health snapshots).
#pragma once

#include <atomic>
#include <cstring>
#include <type_traits>

namespace afsd::rt {

template <typename T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlock holds trivially copyable values only");

 public:
  // Writer thread only. Wait-free.
  void store(const T& value) noexcept {
    const unsigned seq = sequence_.load(std::memory_order_relaxed);
    sequence_.store(seq + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    copy_in(value);
    std::atomic_thread_fence(std::memory_order_release);
    sequence_.store(seq + 2, std::memory_order_relaxed);
  }

  // Any thread. Returns the last complete value; version() tells whether it changed.
  T load() const noexcept {
    T out;
    unsigned before = 0;
    unsigned after = 0;
    do {
      before = sequence_.load(std::memory_order_acquire);
      copy_out(out);
      std::atomic_thread_fence(std::memory_order_acquire);
      after = sequence_.load(std::memory_order_relaxed);
    } while ((before & 1u) != 0 || before != after);
    return out;
  }

  // Even and increasing: the number of completed stores times two.
  unsigned version() const noexcept { return sequence_.load(std::memory_order_acquire); }

 private:
  // Byte-wise copies through relaxed atomics would be the strictly conforming form; the fences
  // order these plain copies on every platform the daemon targets (x86-64, aarch64).
  void copy_in(const T& value) noexcept { std::memcpy(static_cast<void*>(&value_), &value, sizeof(T)); }
  void copy_out(T& out) const noexcept { std::memcpy(static_cast<void*>(&out), &value_, sizeof(T)); }

  std::atomic<unsigned> sequence_{0};
  T value_{};
};

}  // namespace afsd::rt
