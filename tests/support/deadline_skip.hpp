// When the DEM deadline test (tests/daemon/test_daemon_dem.cpp) may not blame the DEM for missed
// loop deadlines. The machine is shared: when the host takes a vCPU away or other programs keep the
// CPUs busy, the loop misses deadlines with no DEM at all (bench/dem-loop-deadlines.sh). So the busy
// window's misses count against the DEM unless the idle window after it, as long, missed deadlines
// too, or the host took the CPUs away long enough in the busy window to cause them all: a miss needs
// the loop to lose most of a period, so S seconds away can cost up to S / period deadlines. S is
// /proc/stat's steal plus what the stall probes lost (tests/support/stall_probe.hpp): some VMs
// take vCPUs away for milliseconds and report no steal.
#pragma once

#include <cstdint>
#include <sstream>
#include <string>

namespace afsd::test {

// The loop over a stretch of time, from loop_health's cumulative counts.
struct LoopWindow {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
};

// Why the busy window's overruns say nothing about the DEM (the test skips); empty when they count.
inline std::string deadline_skip_reason(const LoopWindow& busy, const LoopWindow& idle, double away_busy_s,
                                        double period_s) {
  std::ostringstream why;
  if (busy.overruns == 0) return "";
  if (idle.overruns > 0) {
    why << "the machine misses loop deadlines without the DEM too (" << idle.overruns << " in " << idle.cycles
        << " idle cycles): the DEM window's " << busy.overruns << " overruns say nothing";
  } else if (static_cast<double>(busy.overruns) <= away_busy_s / period_s) {
    why << "the host took " << away_busy_s << " s of CPU while the DEM ran, enough for all of its " << busy.overruns
        << " overruns: they say nothing about the DEM";
  }
  return why.str();
}

}  // namespace afsd::test
