// Wait-free single-writer/single-reader triple buffer: the writer publishes whole values, the reader
// takes the newest one when it wants it. Neither side ever waits or allocates. Used to hand new loop
// parameters (reloaded config, refined model coefficients) to the real-time loop.
#pragma once

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace afsd::rt {

template <typename T>
class TripleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "TripleBuffer holds trivially copyable values only");
  static constexpr std::uint8_t kFresh = 0x4;  // set in middle_ when it holds an unread value
  static constexpr std::uint8_t kIndex = 0x3;

 public:
  explicit TripleBuffer(const T& initial = T{}) : buffers_{initial, initial, initial} {}

  // Writer thread only.
  void publish(const T& value) noexcept {
    buffers_[back_] = value;
    back_ = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
  }

  // Reader thread only: true (and `out` filled) when a value newer than the last taken is there.
  bool take(T& out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    out = buffers_[front_];
    return true;
  }

 private:
  T buffers_[3];
  std::uint8_t back_ = 0;                // writer's
  std::atomic<std::uint8_t> middle_{1};  // shared
  std::uint8_t front_ = 2;               // reader's
};

}  // namespace afsd::rt
