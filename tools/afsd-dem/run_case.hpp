#pragma once

#include <ostream>
#include <string>

namespace afsd::dem::cli {

// `afsd-dem run CASE.yaml`: builds the case, runs it for its duration writing the outputs it asks
// for (VTK snapshots, CSV series, checkpoint) and prints a JSON summary to `out`. A non-empty
// pvd_dir also writes a ParaView time series there every snapshot_every_s of simulated time
// (io::PvdSeries, dem-case.pvd).
struct PvdOutput {
  std::string dir;  // empty: none
  double every_s = 0.01;
};
int run_case(const std::string& path, int threads, const PvdOutput& pvd, std::ostream& out);

}  // namespace afsd::dem::cli
