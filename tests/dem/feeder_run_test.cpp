// Operating points of the reduced feeder case from the settled bed of the dem_settled_bed fixture:
// powder flows through a 3 mm gap, none through a gap below the particle size; afsd-dem feeder and
// export-stl as processes.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "config/dem_case.hpp"
#include "config/feeder_config.hpp"
#include "models/dem/io/checkpoint.hpp"
#include "models/dem/io/feeder_cache.hpp"
#include "models/dem/io/stl.hpp"
#include "tests/support/dem_config.hpp"
#include "tests/support/paraview_files.hpp"
#include "tests/support/process.hpp"

namespace {

using namespace afsd::dem;
namespace fs = std::filesystem;

// The reduced case's config, written once per test program.
const fs::path& reduced_config() {
  static const fs::path file = afsd::test::write_reduced_config(
      fs::temp_directory_path() / ("afsd-feeder-run-" + std::to_string(::getpid())), "off");
  return file;
}
const fs::path& kConfig = reduced_config();

FeederCase reduced_case() { return afsd::config::feeder_case_from_config(afsd::config::load_feeder_config(kConfig)); }

void expect_physical(const FeederResult& r) {
  for (double phi : {r.phi_cell1_mean, r.phi_cell1_min, r.phi_cell1_max, r.phi_cell2_mean}) {
    EXPECT_GE(phi, 0.0);
    EXPECT_LT(phi, 0.74);  // no denser than the densest sphere packing
  }
  EXPECT_LE(r.phi_cell1_min, r.phi_cell1_mean);
  EXPECT_LE(r.phi_cell1_mean, r.phi_cell1_max);
  EXPECT_GT(r.base_force_ratio_mean, 0.0);  // the base carries part of the bed
  EXPECT_LE(r.base_force_ratio_mean, r.base_force_ratio_max);
  EXPECT_TRUE(std::isfinite(r.screw_torque_n_m_mean));
  EXPECT_GT(r.particles, 2000u);
  EXPECT_GT(r.steps, 30000u);
  EXPECT_EQ(r.stopped_by, StopReason::kDuration);  // the reduced case runs without the plateau rule
  EXPECT_NEAR(r.measured_s, r.averaged_to_s - r.averaged_from_s, 1e-12);
  EXPECT_NEAR(r.averaged_from_s, 0.01, 1e-3);  // everything after the transient
}

TEST(FeederRun, PowderFlowsThroughAThreeMillimetreGap) {
  // Delivered powder is counted once the base has carried it out from under the funnel's bottom
  // face: long enough and fast enough for that (2 mm of face at 50 mm/s).
  FeederSettings s = reduced_case().settings();
  s.duration_s = 0.1;
  s.transient_s = 0.01;
  const FeederCase c(reduced_case().rig(), reduced_case().powder(), s);
  const FeederResult r = io::run_feeder_point(c, {50.0, 100.0, 3.0}, AFSD_DEM_TEST_CACHE_DIR);
  EXPECT_GT(r.mfr_g_s, 0.0);
  EXPECT_GT(r.outflow_g, 0.0);
  // Eq. (14) with rho 2700 kg/m^3, D_i 20 mm, D_s 8 mm.
  EXPECT_NEAR(r.nmfr_mm_s, r.mfr_g_s * 1e-3 / (0.25 * kPi * 2700.0 * (4e-4 - 0.64e-4)) * 1e3, 1e-9);
  expect_physical(r);
  EXPECT_NEAR(r.averaged_to_s, 0.1, 1e-3);
  EXPECT_FALSE(r.jammed);
  EXPECT_EQ(r.jammed, r.phi_cell1_mean > 0.6);
}

TEST(FeederRun, NothingFlowsThroughAGapBelowTheParticleSize) {
  const FeederCase c = reduced_case();
  // 0.5 mm: below the smallest class of powder A (about 0.78 mm).
  ASSERT_LT(0.5e-3, c.sizes().min_diameter_m());
  const FeederResult r = io::run_feeder_point(c, {20.0, 100.0, 0.5}, AFSD_DEM_TEST_CACHE_DIR);
  EXPECT_EQ(r.outflow_g, 0.0);
  EXPECT_EQ(r.mfr_g_s, 0.0);
  expect_physical(r);
  EXPECT_NEAR(r.averaged_to_s, 0.03, 1e-3);
  EXPECT_EQ(r.mfr_eq12_g_s, 0.0);  // Eq. (12): no effective gap
}

TEST(FeederRun, SamePointFromTheCacheRunsBitwiseTheSame) {
  const FeederCase c = reduced_case();
  FeederSettings s = c.settings();
  s.duration_s = 0.004;
  s.transient_s = 0.001;
  const FeederCase short_case(c.rig(), c.powder(), s);
  const FeederResult a = io::run_feeder_point(short_case, {10.0, 60.0, 2.0}, AFSD_DEM_TEST_CACHE_DIR);
  const FeederResult b = io::run_feeder_point(short_case, {10.0, 60.0, 2.0}, AFSD_DEM_TEST_CACHE_DIR);
  EXPECT_EQ(a.phi_cell1_mean, b.phi_cell1_mean);
  EXPECT_EQ(a.base_force_ratio_max, b.base_force_ratio_max);
  EXPECT_EQ(a.screw_torque_n_m_mean, b.screw_torque_n_m_mean);
}

TEST(FeederRun, ACorruptCachedBedIsAnErrorNamingTheFile) {
  const FeederCase c = reduced_case();
  const fs::path dir = fs::path(AFSD_DEM_TEST_CACHE_DIR) / ("corrupt-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path bed = io::settled_bed_path(c, dir);
  std::ofstream(bed) << "not a checkpoint";
  try {
    io::settled_feeder_engine(c, 3.0, dir);
    FAIL() << "a corrupt bed loaded";
  } catch (const io::CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(bed.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(bed));  // never silently replaced
  fs::remove_all(dir);
}

const std::string kTool = std::string(AFSD_BIN_DIR) + "/afsd-dem";

TEST(AfsdDemFeederCli, JsonCarriesTheDocumentedKeys) {
  const auto r =
      afsd::test::run_process({kTool, "feeder", "--config", kConfig.string(), "--cache-dir", AFSD_DEM_TEST_CACHE_DIR,
                               "--gap-mm", "3", "--u-mm-s", "20", "--omega-rpm", "100", "--duration-s", "0.003",
                               "--transient-s", "0.001", "--threads", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"mfr_g_s", "nmfr_mm_s", "phi_cell1_mean", "phi_cell1_min", "phi_cell1_max", "phi_cell2_mean",
                          "base_force_ratio_mean", "base_force_ratio_max", "screw_torque_n_m_mean", "jammed",
                          "particles", "steps", "wall_s", "particle_steps_per_s", "transient_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["jammed"].is_boolean());
  EXPECT_DOUBLE_EQ(j["transient_s"].get<double>(), 0.001);
  EXPECT_FALSE(j["settled_now"].get<bool>());
}

// --pvd: the series ParaView opens, read back. Every snapshot lists the particles and the base,
// funnel and screw; the times are the point's simulated times; the last particles file holds the
// particles the run ends with; the screw is drawn turned by omega t, the funnel written once.
TEST(AfsdDemFeederCli, PvdSeriesHasEverySnapshotWithTheScrewTurning) {
  const fs::path dir = fs::temp_directory_path() / ("afsd-feeder-pvd-" + std::to_string(::getpid()));
  const double omega_rpm = 100.0;
  const auto r = afsd::test::run_process({kTool,
                                          "feeder",
                                          "--config",
                                          kConfig.string(),
                                          "--cache-dir",
                                          AFSD_DEM_TEST_CACHE_DIR,
                                          "--gap-mm",
                                          "3",
                                          "--u-mm-s",
                                          "20",
                                          "--omega-rpm",
                                          std::to_string(omega_rpm),
                                          "--duration-s",
                                          "0.004",
                                          "--transient-s",
                                          "0.001",
                                          "--fixed-duration",
                                          "--threads",
                                          "1",
                                          "--pvd",
                                          dir.string(),
                                          "--snapshot-every-s",
                                          "0.002",
                                          "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto entries = afsd::test::read_pvd(dir / "feeder.pvd");
  const std::vector<std::string> parts = {"particles", "base", "funnel", "screw"};
  ASSERT_EQ(entries.size() % parts.size(), 0u);
  const std::size_t snapshots = entries.size() / parts.size();
  ASSERT_GE(snapshots, 3u);  // t = 0, 0.002, 0.004
  for (std::size_t k = 0; k < entries.size(); ++k) {
    EXPECT_EQ(entries[k].part, static_cast<int>(k % parts.size()));
    EXPECT_EQ(entries[k].name, parts[k % parts.size()]);
    EXPECT_EQ(entries[k].timestep, entries[k - k % parts.size()].timestep);
    if (k >= parts.size()) {
      EXPECT_GT(entries[k].timestep, entries[k - parts.size()].timestep);
    }
    EXPECT_TRUE(fs::exists(dir / entries[k].file)) << entries[k].file;
  }
  const auto& last = entries[entries.size() - parts.size()];
  EXPECT_EQ(entries[0].timestep, 0.0);
  const double end_s = j["steps"].get<double>() * j["dt_s"].get<double>();
  EXPECT_NEAR(last.timestep, end_s, 1e-9 * end_s);
  EXPECT_EQ(afsd::test::read_vtu(dir / last.file).points.size(), j["particles"].get<std::size_t>());
  EXPECT_EQ(entries[2].file, entries[entries.size() - 2].file);  // the funnel does not move
  const auto screw0 = afsd::test::read_vtu(dir / entries[3].file);
  const auto screw1 = afsd::test::read_vtu(dir / entries.back().file);
  ASSERT_EQ(screw0.points.size(), screw1.points.size());
  // The screw turns about the z axis: each vertex by the same angle omega t, in x-y.
  const double expected = omega_rpm * 2.0 * M_PI / 60.0 * last.timestep;
  std::size_t checked = 0;
  for (std::size_t k = 0; k < screw0.points.size(); k += 97) {
    const Vec3 a = screw0.points[k], b = screw1.points[k];
    if (std::hypot(a.x, a.y) < 1e-3) continue;  // near the axis the angle is poorly defined
    const double turned = std::remainder(std::atan2(b.y, b.x) - std::atan2(a.y, a.x), 2.0 * M_PI);
    EXPECT_NEAR(std::abs(turned), expected, 1e-5) << "vertex " << k;
    EXPECT_NEAR(b.z, a.z, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 10u);
  fs::remove_all(dir);
}

TEST(AfsdDemFeederCli, BadArgumentsExitTwoNamingTheArgument) {
  auto r = afsd::test::run_process({kTool, "feeder", "--config", kConfig.string(), "--gap-mm", "-1"});
  EXPECT_EQ(r.exit_code, 105) << r.err;  // CLI11's validation failure
  EXPECT_NE(r.err.find("--gap-mm"), std::string::npos) << r.err;
  r = afsd::test::run_process({kTool, "feeder", "--config", kConfig.string(), "--cache-dir", AFSD_DEM_TEST_CACHE_DIR,
                               "--duration-s", "0.01", "--transient-s", "0.02", "--threads", "1"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("transient_s"), std::string::npos) << r.err;
}

TEST(AfsdDemExportStl, ScrewAndFunnelReadBackAsTheCaseMeshes) {
  const FeederCase c = reduced_case();
  const fs::path dir = fs::temp_directory_path() / ("afsd-stl-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const std::string part : {"screw", "funnel"}) {
    const fs::path out = dir / (part + ".stl");
    const auto r = afsd::test::run_process({kTool, "export-stl", "--config", kConfig.string(), "--part", part, "--out",
                                            out.string(), "--outlet", "contracting"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    FeederRig rig = c.rig();
    rig.outlet = Outlet::kContracting;
    const FeederCase contracting(rig, c.powder(), c.settings());
    const TriangleMesh expected = part == "screw" ? contracting.screw_mesh() : contracting.funnel_mesh();
    const TriangleMesh read = io::read_stl(out.string(), 1e-3);  // written in mm
    EXPECT_EQ(read.triangles.size(), expected.triangles.size()) << part;
    double rho_max = 0.0;
    for (const auto& v : read.vertices_m) rho_max = std::max(rho_max, std::hypot(v.x, v.y));
    EXPECT_NEAR(rho_max, part == "screw" ? 8e-3 : 12e-3, 1e-6) << part;  // D_b / 2; D_i / 2 + the 2 mm wall
  }
  fs::remove_all(dir);
}

// bench/dem-sweep.sh on the reduced case: a two-point grid, each point's result written, and the
// points files it writes are ones afsd-model fit and calibrate accept.
TEST(DemSweep, WritesPointsFilesThatFitAndCalibrateAccept) {
  const fs::path dir = fs::temp_directory_path() / ("afsd-dem-sweep-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "work");
  // The fixture's settled bed, so the sweep need not settle one.
  fs::copy(AFSD_DEM_TEST_CACHE_DIR, dir / "work" / "cache", fs::copy_options::recursive);
  std::ofstream(dir / "grid.csv") << "u_mm_s,omega_rpm,gap_mm\n20,100,3.0\n20,60,2.0\n";
  const std::string build = fs::path(AFSD_BIN_DIR).parent_path().string();
  const auto r = afsd::test::run_process({"/usr/bin/env", "JOBS=1", "WORK=" + (dir / "work").string(),
                                          "OUT=" + (dir / "out").string(), "CONFIG=" + kConfig.string(), "bash",
                                          std::string(AFSD_SOURCE_DIR) + "/bench/dem-sweep.sh",
                                          (dir / "grid.csv").string(), build});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("# 2 points done"), std::string::npos) << r.out;
  for (const char* name : {"u20-w100-g3.0.json", "u20-w60-g2.0.json"}) {
    EXPECT_TRUE(fs::exists(dir / "work" / "runs" / name)) << name;
  }
  std::stringstream points;
  points << std::ifstream(dir / "out" / "dem-sweep-points.csv").rdbuf();
  EXPECT_EQ(points.str().substr(0, points.str().find('\n')), "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed");
  const std::string model = std::string(AFSD_BIN_DIR) + "/afsd-model";
  const auto fit = afsd::test::run_process(
      {model, "--config", kConfig.string(), "fit", "--csv", (dir / "out" / "dem-sweep-jam.csv").string()});
  EXPECT_EQ(fit.exit_code, 0) << fit.err;
  const auto calibrate = afsd::test::run_process(
      {model, "--config", kConfig.string(), "calibrate", "--points", (dir / "out" / "dem-sweep-points.csv").string()});
  EXPECT_EQ(calibrate.exit_code, 0) << calibrate.err;
  fs::remove_all(dir);
}

}  // namespace
