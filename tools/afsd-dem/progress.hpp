// Runs an engine for a number of steps in chunks, with a one-line progress display on a terminal
// (simulated time, percent, particle-steps per second, ETA) and nothing otherwise.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

#include "models/dem/engine.hpp"

namespace afsd::dem::cli {

class Progress {
 public:
  explicit Progress(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO) != 0) {}

  // Runs `steps` steps; between chunks of `chunk` steps it calls `between` (probes, output) if set.
  void run(Engine& e, std::uint64_t steps, std::uint64_t chunk = 2000, const std::function<void()>& between = nullptr) {
    const auto start = std::chrono::steady_clock::now();
    auto last_print = start;
    std::uint64_t done = 0, particle_steps = 0;
    while (done < steps) {
      const std::uint64_t n = std::min(chunk, steps - done);
      e.run(n);
      done += n;
      particle_steps += n * e.size();
      if (between) between();
      const auto now = std::chrono::steady_clock::now();
      if (tty_ && (now - last_print > std::chrono::milliseconds(500) || done == steps)) {
        last_print = now;
        const double wall_s = std::chrono::duration<double>(now - start).count();
        const double rate = wall_s > 0 ? static_cast<double>(particle_steps) / wall_s : 0.0;
        const double eta_s = done > 0 ? wall_s * static_cast<double>(steps - done) / static_cast<double>(done) : 0.0;
        std::fprintf(stderr, "\r%s: t = %.4f s  %5.1f %%  %.3g particle-steps/s  ETA %.0f s   ", label_.c_str(),
                     e.time_s(), 100.0 * static_cast<double>(done) / static_cast<double>(steps), rate, eta_s);
        if (done == steps) std::fprintf(stderr, "\n");
        std::fflush(stderr);
      }
    }
  }

 private:
  std::string label_;
  bool tty_;
};

}  // namespace afsd::dem::cli
