// Case files for `afsd-dem run`: materials, walls, particle insertion, duration and outputs, read
// with the strict YamlMap reader so every mistake is reported with file, line, key and what is
// allowed. The format is documented in docs/dem-case-files.md.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "models/dem/engine.hpp"
#include "models/dem/insertion.hpp"
#include "models/dem/size_distribution.hpp"

namespace afsd::dem::io {

struct CaseInsertion {
  CylinderRegion region;
  InsertRequest request;
  std::uint64_t seed = 1;
};

struct CaseProbe {
  std::string name;
  CylinderRegion region;
};

struct Case {
  std::string path;
  EngineConfig engine;
  std::vector<Wall> walls;
  std::optional<SizeDistribution> sizes;
  std::optional<CaseInsertion> insertion;
  std::vector<CaseProbe> probes;  // packing fraction (Eq. 10), count and mass, in the CSV and summary
  double duration_s = 0.0;
  std::string output_directory;
  double vtk_every_s = 0.0;  // 0: no snapshots
  double csv_every_s = 0.0;  // 0: no time series
  bool write_checkpoint = false;
  std::string restart_path;  // empty: start fresh
};

// Throws afsd::config::ConfigError for anything wrong in the file (and std::runtime_error for a
// wall mesh file that cannot be read).
Case load_case(const std::string& path);

// The engine of a case with its walls and (unless restarting) its inserted particles.
std::unique_ptr<Engine> build_engine(const Case& c, int threads);

}  // namespace afsd::dem::io
