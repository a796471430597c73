// How long the CPUs were taken away from real-time threads, measured as bench/soak.sh does: one
// probe thread per CPU of the process, pinned there at SCHED_FIFO, waking four times per loop period
// and noting each wake later than a threshold. Some VMs report no steal in /proc/stat although their
// vCPUs are taken away for milliseconds (the development VM: 0 steal all day, while a bare
// SCHED_FIFO thread woke 2-5 ms late a few times a minute); a probe sees those stalls as the loop
// does. Unlike the soak's probes these sit one above the loop, so no thread of the process (the
// loop, the simulated drives one below it, the DEM at idle priority) can delay them: what they lose
// is what the host or the kernel took. Each wake costs the loop a few microseconds. Without
// permission for SCHED_FIFO no probe runs and lost_s() is 0 (the test then judges on /proc/stat's
// steal alone).
#pragma once

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

namespace afsd::test {

class StallProbes {
 public:
  // `priority`: one above the loop's SCHED_FIFO priority; `period_s`: a quarter of the loop period;
  // a wake later than `late_s` is noted.
  StallProbes(int priority, double period_s, double late_s) : period_s_(period_s), late_s_(late_s) {
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    if (sched_getaffinity(0, sizeof(cpus), &cpus) != 0) return;
    for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
      if (!CPU_ISSET(cpu, &cpus)) continue;
      auto& probe = *probes_.emplace_back(std::make_unique<Probe>());
      probe.late.reserve(kMaxLateWakes);
      probe.thread = std::thread([this, &probe, cpu, priority] { run(probe, cpu, priority); });
    }
    for (const auto& probe : probes_) {
      while (!probe->started.load()) std::this_thread::yield();
    }
  }
  ~StallProbes() { stop(); }
  StallProbes(const StallProbes&) = delete;
  StallProbes& operator=(const StallProbes&) = delete;

  // Whether every CPU has a probe running at SCHED_FIFO (as root).
  bool running() const {
    return !probes_.empty() && std::all_of(probes_.begin(), probes_.end(), [](const auto& p) { return p->fifo; });
  }

  void stop() {
    stop_.store(true);
    for (const auto& probe : probes_) {
      if (probe->thread.joinable()) probe->thread.join();
    }
  }

  // The longest the CPUs can have been away between two instants (CLOCK_REALTIME, ns since the
  // epoch, as loop_health's time_unix_ns): each late wake at t, late by L, bounds a stall to
  // [t - L - period, t] (the probe fell due within the first period of the stall); the spans of all
  // probes merged, so one stall of the whole VM that every probe saw counts once. Call after stop().
  double lost_s(double begin_unix_ns, double end_unix_ns) const {
    std::vector<std::pair<double, double>> spans;
    for (const auto& probe : probes_) {
      for (const auto& [woke_ns, late_s] : probe->late) {
        if (woke_ns >= begin_unix_ns && woke_ns <= end_unix_ns) {
          spans.emplace_back(woke_ns / 1e9 - late_s - period_s_, woke_ns / 1e9);
        }
      }
    }
    std::sort(spans.begin(), spans.end());
    double lost = 0.0, end = -std::numeric_limits<double>::infinity();
    for (auto [begin, stop] : spans) {
      begin = std::max(begin, end);
      if (stop > begin) {
        lost += stop - begin;
        end = stop;
      }
    }
    return lost;
  }

 private:
  static constexpr std::size_t kMaxLateWakes = 100'000;  // per probe; reserved, so noting never allocates

  struct Probe {
    std::thread thread;
    std::atomic<bool> started{false};
    bool fifo = false;                            // written before `started`
    std::vector<std::pair<double, double>> late;  // (wake, CLOCK_REALTIME ns; lateness, s)
  };

  static std::int64_t ns(clockid_t clock) {
    timespec ts{};
    clock_gettime(clock, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }

  void run(Probe& probe, int cpu, int priority) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    const sched_param param{priority};
    probe.fifo = pthread_setaffinity_np(pthread_self(), sizeof(one), &one) == 0 &&
                 pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
    probe.started.store(true);
    if (!probe.fifo) return;
    const auto period_ns = static_cast<std::int64_t>(period_s_ * 1e9);
    std::int64_t due_ns = ns(CLOCK_MONOTONIC);
    while (!stop_.load(std::memory_order_relaxed)) {
      due_ns += period_ns;
      const timespec due{static_cast<time_t>(due_ns / 1'000'000'000), static_cast<long>(due_ns % 1'000'000'000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, nullptr) != 0) {}
      const double late_s = static_cast<double>(ns(CLOCK_MONOTONIC) - due_ns) / 1e9;
      if (late_s > late_s_ && probe.late.size() < kMaxLateWakes) {
        probe.late.emplace_back(static_cast<double>(ns(CLOCK_REALTIME)), late_s);
      }
      if (late_s > std::max(period_s_, late_s_)) due_ns = ns(CLOCK_MONOTONIC);  // no burst to catch up
    }
  }

  double period_s_;
  double late_s_;
  std::atomic<bool> stop_{false};
  std::vector<std::unique_ptr<Probe>> probes_;  // each probe's thread holds a reference to it
};

}  // namespace afsd::test
