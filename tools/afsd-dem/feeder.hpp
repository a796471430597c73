// afsd-dem feeder and afsd-dem export-stl: the screw-feeder case (models/dem/feeder_case.hpp) from the
// daemon's config, one operating point per run.
#pragma once

#include <string>

#include "models/dem/feeder_case.hpp"

namespace afsd::dem::cli {

struct FeederOptions {
  std::string config_path;  // empty: the shipped config
  std::string powder;       // empty: the config's
  FeederPoint point;
  double duration_s = 0.0;       // 0: the config's dem.duration_s
  double transient_s = -1.0;     // < 0: the config's dem.transient_s
  bool until_steady = false;     // --until-steady: stop at the plateau (dem.steady_*), at most duration_s
  bool fixed_duration = false;   // --fixed-duration: run the whole duration_s (neither: dem.until_steady)
  double steady_window_s = 0.0;  // 0: the config's dem.steady_window_s
  int threads = 0;               // 0: all cores
  std::string outlet;            // empty: the config's
  std::string cache_dir;         // empty: the config's / default
  std::string vtk_dir;           // legacy VTK: particle snapshots, the screw and funnel in their reference pose
  std::string pvd_dir;           // a ParaView time series (io::PvdSeries)
  double snapshot_every_s = 0.01;
  std::string csv;  // probe time series
  bool json = false;
};
int run_feeder(const FeederOptions& o);

struct ExportOptions {
  std::string config_path;
  std::string part;  // screw | funnel
  std::string outlet;
  std::string out;           // empty: PART.stl
  std::string units = "mm";  // mm | m
  bool ascii = false;
};
int export_stl(const ExportOptions& o);

}  // namespace afsd::dem::cli
