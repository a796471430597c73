// Bounded single-producer/single-consumer queue for hand-offs out of (and into) the real-time loop.
// Storage is inline and fixed at compile time, so push and pop never allocate, never lock and never
// wait: a full queue refuses the push (the producer counts the drop) instead of blocking the loop.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <new>
#include <type_traits>

namespace afsd::rt {

template <typename T, std::size_t Capacity>
class SpscQueue {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two");
  // Copying must be a plain memory copy: no allocation, no exception on the loop's side.
  static_assert(std::is_trivially_copyable_v<T>, "SpscQueue holds trivially copyable samples only");

 public:
  // Producer thread only. False when full; the sample is not queued.
  bool try_push(const T& value) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_cache_ == Capacity) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail - head_cache_ == Capacity) return false;
    }
    slots_[tail & kMask] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer thread only. False when empty.
  bool try_pop(T& out) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return false;
    }
    out = slots_[head & kMask];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Either thread; exact only when the other side is idle.
  std::size_t size_approx() const noexcept {
    return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
  }

 private:
  static constexpr std::size_t kMask = Capacity - 1;
  // Separate cache lines so producer and consumer do not false-share their indices.
  static constexpr std::size_t kLine = 64;

  alignas(kLine) std::atomic<std::size_t> head_{0};  // next slot to pop; written by the consumer
  std::size_t tail_cache_ = 0;                       // consumer's last view of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // next slot to push; written by the producer
  std::size_t head_cache_ = 0;                       // producer's last view of head_
  alignas(kLine) std::array<T, Capacity> slots_{};
};

}  // namespace afsd::rt
