// Rate decimation for telemetry: the loop produces at its own rate (500 Hz), DDS carries the newest
// sample at a lower one (50 Hz). Pure and clock-free, so tests drive it with synthetic time.
#pragma once

#include <cmath>
#include <cstdint>

namespace afsd::dds {

class Decimator {
 public:
  explicit Decimator(double rate_hz) : period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))) {}

  // True when a sample is due at now_ns (monotonic). Dues stay on a fixed grid so the average
  // rate is exact despite a jittery caller; after a stall longer than a period the grid restarts at
  // now rather than firing a burst to catch up.
  bool due(std::int64_t now_ns) noexcept {
    if (!started_) {  // the grid starts at the first call
      started_ = true;
      next_ns_ = now_ns + period_ns_;
      return true;
    }
    if (now_ns < next_ns_) return false;
    next_ns_ = (now_ns - next_ns_ >= period_ns_) ? now_ns + period_ns_ : next_ns_ + period_ns_;
    return true;
  }

  std::int64_t period_ns() const noexcept { return period_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;
  bool started_ = false;
};

}  // namespace afsd::dds
