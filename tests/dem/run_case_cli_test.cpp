// afsd-dem run CASE --pvd DIR: the case's ParaView time series, read back (the feeder's is in
// feeder_run_test.cpp): one snapshot at the start and one every --snapshot-every-s, at the engine's
// time (the end of the step that reaches it), with the particles and each wall, the turning plate redrawn and the floor
// written once.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <fstream>
#include <string>

#include "models/dem/io/stl.hpp"
#include "tests/support/paraview_files.hpp"
#include "tests/support/process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace afsd::dem;

const char* kCase = R"(duration_s: 0.002
particles:
  sizes: mono
  diameter_mm: 0.91
  insert:
    base_center_mm: "0 0 1"
    axis: "0 0 1"
    radius_mm: 4
    height_mm: 4
    count: 20
    seed: 3
walls:
  floor:
    type: plane
    point_mm: "0 0 0"
    normal: "0 0 1"
  plate:
    type: stl
    file: plate.stl
    unit_m: 0.001
    motion:
      rpm: 600
      axis: "0 0 1"
)";

TEST(AfsdDemRunCli, PvdSeriesHasTheStartAndEverySnapshotAfter) {
  const fs::path dir = fs::temp_directory_path() / ("afsd-dem-run-pvd-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "case.yaml") << kCase;
  TriangleMesh plate;
  plate.vertices_m = {{-5, -5, 8}, {5, -5, 8}, {5, 5, 8}};
  plate.triangles = {{0, 1, 2}};
  io::write_stl_binary((dir / "plate.stl").string(), plate);
  const auto r =
      afsd::test::run_process({std::string(AFSD_BIN_DIR) + "/afsd-dem", "run", (dir / "case.yaml").string(),
                               "--threads", "1", "--pvd", (dir / "series").string(), "--snapshot-every-s", "0.001"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double dt_s = nlohmann::json::parse(r.out)["dt_s"].get<double>();
  const auto entries = afsd::test::read_pvd(dir / "series" / "dem-case.pvd");
  const std::array<std::string, 3> parts = {"particles", "floor", "plate"};
  ASSERT_EQ(entries.size(), 3u * parts.size());  // t = 0, 0.001, 0.002
  for (std::size_t k = 0; k < entries.size(); ++k) {
    // At the end of the step that reaches the interval: within one step of it.
    const std::size_t snapshot = k / parts.size();
    EXPECT_NEAR(entries[k].timestep, 0.001 * static_cast<double>(snapshot), dt_s) << k;
    EXPECT_EQ(entries[k].name, parts[k % 3]);
    EXPECT_TRUE(fs::exists(dir / "series" / entries[k].file)) << entries[k].file;
  }
  EXPECT_EQ(afsd::test::read_vtu(dir / "series" / entries[6].file).points.size(), 20u);
  EXPECT_EQ(entries[1].file, entries[7].file);
  EXPECT_NE(entries[2].file, entries[8].file);
  fs::remove_all(dir);
}

}  // namespace
