// Absolute-time periodic wake-ups for the real-time loop (docs/architecture.md section 3):
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) on a schedule fixed at start, so the period does
// not drift with the work done in each cycle. A cycle that ends after the next deadline is an
// overrun: the missed deadlines are counted and the schedule skips ahead instead of bursting.
#pragma once

#include <time.h>

#include <cstdint>

namespace afsd::rt {

inline std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class CycleTimer {
 public:
  explicit CycleTimer(std::int64_t period_ns) : period_ns_(period_ns) {}

  void start(std::int64_t now_ns) { next_ns_ = now_ns + period_ns_; }

  // Sleeps until the next deadline and returns the time it woke (CLOCK_MONOTONIC, ns): the cycle's
  // one reading of the clock at its start. The wake-up latency is that minus scheduled_ns().
  std::int64_t wait() {
    timespec deadline{};
    deadline.tv_sec = static_cast<time_t>(next_ns_ / 1'000'000'000);
    deadline.tv_nsec = static_cast<long>(next_ns_ % 1'000'000'000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) != 0) {
      // EINTR: a signal; sleep again to the same absolute deadline.
    }
    const std::int64_t woke_ns = monotonic_ns();
    scheduled_ns_ = next_ns_;
    next_ns_ += period_ns_;
    return woke_ns;
  }

  // Call after the cycle's work with the time it ended. Counts the deadlines already missed and skips them.
  void end_of_cycle(std::int64_t now_ns) {
    if (now_ns < next_ns_) return;
    const std::int64_t missed = (now_ns - next_ns_) / period_ns_ + 1;
    overruns_ += static_cast<std::uint64_t>(missed);
    next_ns_ += missed * period_ns_;
  }

  std::int64_t period_ns() const { return period_ns_; }
  std::int64_t scheduled_ns() const { return scheduled_ns_; }
  std::uint64_t overruns() const { return overruns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;
  std::int64_t scheduled_ns_ = 0;
  std::uint64_t overruns_ = 0;
};

}  // namespace afsd::rt
