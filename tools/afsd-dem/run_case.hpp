#pragma once

#include <ostream>
#include <string>

namespace afsd::dem::cli {

// `afsd-dem run CASE.yaml`: builds the case, runs it for its duration writing the outputs it asks
// for (VTK snapshots, CSV series, checkpoint) and prints a JSON summary to `out`.
int run_case(const std::string& path, int threads, std::ostream& out);

}  // namespace afsd::dem::cli
