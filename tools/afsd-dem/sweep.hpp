// afsd-dem sweep: a grid of feeder operating points on a cluster's batch scheduler (Slurm), one
// point per array task, and the collection of their results into the points CSVs that `afsd-model
// fit` and `afsd-model calibrate` read (docs/dem-twin.md, "Sweeps on a cluster").
//
//   afsd-dem sweep --slurm --grid GRID.csv --dir SHARED [--cpus-per-task 2] [--partition P]
//                  [--time-limit-min M] [--config FILE] [--cache-dir DIR]
//       writes SHARED/grid.csv and SHARED/sweep-job.sh, submits one job that settles the bed and a
//       job array that depends on it (task i runs row i of the grid), prints the array's job ID;
//   afsd-dem sweep --slurm --dir SHARED --missing   resubmits only the points without a result;
//   afsd-dem sweep --slurm --dir SHARED --only NAME[,NAME]   resubmits those points;
//   afsd-dem sweep --collect SHARED [--out-dir D]
//       writes D/dem-sweep-points.csv (u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed) and
//       D/dem-sweep-jam.csv (u_mm_s,omega_rpm,gap_mm,jammed) from the points done, lists each point
//       without a result (and its task's last error line) and exits 3 when there is one.
//
// The directory layout is bench/dem-sweep.sh's: SHARED/runs/NAME.json (written under a temporary
// name and renamed when the point ends, so a killed task leaves none), NAME.csv (probes), NAME.err;
// NAME is uU-wOMEGA-gGAP with the grid's own text (u20-w100-g3.5). SHARED must be visible to every
// node at the same path.
#pragma once

#include <string>
#include <vector>

namespace afsd::dem::cli {

struct SweepOptions {
  bool slurm = false;
  std::string collect_dir;  // --collect DIR
  std::string grid;         // --grid (submission: required the first time; collect: default DIR/grid.csv)
  std::string dir;          // --dir (submission)
  std::string config_path;  // --config: the feeder config the points run (default: the shipped one)
  std::string cache_dir;    // --cache-dir: settled beds (default: DIR/cache)
  int cpus_per_task = 2;
  std::string partition;
  int time_limit_min = 0;  // 0: the partition's
  bool missing = false;
  std::vector<std::string> only;
  std::string out_dir;  // collect: default the collected DIR
};
int run_sweep(const SweepOptions& o);

}  // namespace afsd::dem::cli
