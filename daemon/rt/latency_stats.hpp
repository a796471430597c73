// Wake-up latency and compute-time statistics for the real-time loop: min, mean, p99, max over a
// fixed histogram (1 us bins up to 5 ms, one overflow bin; the exact max is kept apart). Recording is
// O(1) with no allocation; the percentile scan runs on a snapshot, outside the cycle's hot path.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

namespace afsd::rt {

struct LatencySummary {
  double min_us = 0.0;
  double mean_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  std::uint64_t samples = 0;
};

class LatencyHistogram {
 public:
  static constexpr std::size_t kBins = 5000;  // 1 us each

  void record(std::int64_t ns) {
    const std::int64_t clamped_ns = std::max<std::int64_t>(ns, 0);
    const auto bin = static_cast<std::size_t>(clamped_ns / 1000);
    ++bins_[std::min(bin, kBins)];
    min_ns_ = std::min(min_ns_, clamped_ns);
    max_ns_ = std::max(max_ns_, clamped_ns);
    sum_ns_ += static_cast<double>(clamped_ns);
    ++count_;
  }

  void reset() { *this = LatencyHistogram{}; }

  std::uint64_t count() const { return count_; }

  // p in (0, 1]: the upper edge of the bin holding that share of samples (the max if it overflows).
  double percentile_us(double p) const {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(p * static_cast<double>(count_) + 0.5);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins_[i];
      if (seen >= std::max<std::uint64_t>(rank, 1)) return std::min(static_cast<double>(i + 1), max_ns_ / 1000.0);
    }
    return static_cast<double>(max_ns_) / 1000.0;
  }

  LatencySummary summary() const {
    LatencySummary s;
    s.samples = count_;
    if (count_ == 0) return s;
    s.min_us = static_cast<double>(min_ns_) / 1000.0;
    s.max_us = static_cast<double>(max_ns_) / 1000.0;
    s.mean_us = sum_ns_ / static_cast<double>(count_) / 1000.0;
    s.p99_us = percentile_us(0.99);
    return s;
  }

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::int64_t min_ns_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
  std::uint64_t count_ = 0;
};

}  // namespace afsd::rt
