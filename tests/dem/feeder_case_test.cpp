// The feeder case without running it: geometry, validation, the settled-bed key, the dem: config.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "config/feeder_config.hpp"
#include "config/yaml_reader.hpp"
#include "models/dem/feeder_case.hpp"
#include "models/dem/io/feeder_cache.hpp"

namespace {

using namespace afsd::dem;
namespace fs = std::filesystem;

double rho(const Vec3& v) { return std::hypot(v.x, v.y); }

TEST(FeederCase, ScrewMeshSpansShaftToBladeFromTheScrewBottomUp) {
  const FeederCase c({}, {}, {});
  const TriangleMesh m = c.screw_mesh();
  ASSERT_GT(m.triangles.size(), 1000u);
  double rho_max = 0.0, z_min = 1.0;
  for (const auto& v : m.vertices_m) {
    rho_max = std::max(rho_max, rho(v));
    z_min = std::min(z_min, v.z);
  }
  EXPECT_NEAR(rho_max, 8e-3, 1e-9);  // D_b / 2
  EXPECT_NEAR(z_min, 4e-3, 1e-12);   // screw_bottom_above_outlet_mm
  // The blade's underside rises one pitch per turn: at angle 0 one turn up it is at 4 + 8 mm.
  bool found_turn = false;
  for (const auto& v : m.vertices_m) {
    if (std::abs(v.x - 8e-3) < 1e-9 && std::abs(v.y) < 1e-9 && std::abs(v.z - 12e-3) < 1e-9) found_turn = true;
  }
  EXPECT_TRUE(found_turn);
}

// A zero-area triangle has no defined closest point (0/0): a particle touching one turns to NaN.
TEST(FeederCase, MeshesHaveNoDegenerateTriangles) {
  FeederRig contracting;
  contracting.outlet = Outlet::kContracting;
  for (const TriangleMesh& m : {FeederCase({}, {}, {}).screw_mesh(), FeederCase(contracting, {}, {}).funnel_mesh()}) {
    for (const auto& t : m.triangles) {
      const Vec3 a = m.vertices_m[t[0]], b = m.vertices_m[t[1]], c = m.vertices_m[t[2]];
      ASSERT_GT(norm(cross(b - a, c - a)), 1e-12) << "zero-area triangle";
    }
  }
}

TEST(FeederCase, ContractingFunnelNarrowsToItsOutletBelowTheScrew) {
  FeederRig rig;
  rig.outlet = Outlet::kContracting;
  const FeederCase c(rig, {}, {});
  double rho_outlet = 1.0, rho_top = 0.0;
  for (const auto& v : c.funnel_mesh().vertices_m) {
    if (std::abs(v.z) < 1e-12) rho_outlet = std::min(rho_outlet, rho(v));
    if (v.z > 4e-3 + 1e-9) rho_top = std::max(rho_top, rho(v));
  }
  EXPECT_NEAR(rho_outlet, 6e-3, 1e-9);
  EXPECT_NEAR(rho_top, 10e-3, 1e-9);
  // The straight funnel is an exact cylinder wall; the contracting one a mesh.
  EXPECT_EQ(FeederCase({}, {}, {}).make_engine(3.0)->wall(FeederCase::kFunnelWall).geometry().index(), 1u);
  EXPECT_EQ(c.make_engine(3.0)->wall(FeederCase::kFunnelWall).geometry().index(), 2u);
}

TEST(FeederCase, EngineHasTheBaseAGapBelowTheOutlet) {
  const FeederCase c({}, {}, {});
  auto e = c.make_engine(2.5);
  const auto& base = std::get<PlaneGeometry>(e->wall(FeederCase::kBaseWall).geometry());
  EXPECT_DOUBLE_EQ(base.point_m.z, -2.5e-3);
  EXPECT_EQ(e->wall(FeederCase::kScrewWall).name(), "screw");
  // 0.2 of the Rayleigh time of the smallest powder A class.
  EXPECT_NEAR(e->dt_s(), 0.2 * e->rayleigh_time_s(), 1e-15);
  EXPECT_GT(e->dt_s(), 5e-7);
  EXPECT_LT(e->dt_s(), 1.2e-6);
}

TEST(FeederCase, ImpossibleRigsAreRefusedNamingTheField) {
  auto message = [](FeederRig rig, FeederSettings s = {}) -> std::string {
    try {
      FeederCase c(rig, {}, s);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  FeederRig wide;
  wide.blade_diameter_mm = 20.0;
  EXPECT_NE(message(wide).find("blade_diameter_mm"), std::string::npos) << message(wide);
  FeederRig thick;
  thick.blade_thickness_mm = 9.0;
  EXPECT_NE(message(thick).find("blade_thickness_mm"), std::string::npos);
  FeederRig low;
  low.fill_height_mm = 3.0;
  EXPECT_NE(message(low).find("fill_height_mm"), std::string::npos);
  FeederRig narrow;
  narrow.outlet = Outlet::kContracting;
  narrow.contracting_outlet_diameter_mm = 1.5;
  EXPECT_NE(message(narrow).find("contracting_outlet_diameter_mm"), std::string::npos);
  FeederSettings s;
  s.transient_s = 1.0;
  EXPECT_NE(message({}, s).find("transient_s"), std::string::npos);
}

TEST(FeederCase, RunRefusesAPointForAnotherGapOrOutOfRange) {
  const FeederCase c({}, {}, {});
  auto e = c.make_engine(3.0);
  try {
    c.run(*e, {20.0, 100.0, 2.0});
    FAIL();
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("gap_mm"), std::string::npos) << err.what();
  }
  try {
    c.run(*e, {-1.0, 100.0, 3.0});
    FAIL();
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("u_mm_s"), std::string::npos) << err.what();
  }
  // An engine without a settled bed is refused too.
  EXPECT_THROW(c.run(*e, {20.0, 100.0, 3.0}), std::invalid_argument);
}

TEST(FeederCase, SettledBedKeyFollowsWhatShapesTheBed) {
  const FeederCase a({}, {}, {});
  EXPECT_EQ(a.settled_bed_key(), FeederCase({}, {}, {}).settled_bed_key());
  FeederRig rig;
  rig.pitch_mm = 10.0;
  EXPECT_NE(a.settled_bed_key(), FeederCase(rig, {}, {}).settled_bed_key());
  FeederPowder powder;
  powder.material.density_kg_m3 = 950.0;
  EXPECT_NE(a.settled_bed_key(), FeederCase({}, powder, {}).settled_bed_key());
  // The operating point and the run length do not shape the bed.
  FeederSettings longer;
  longer.duration_s = 2.0;
  EXPECT_EQ(a.settled_bed_key(), FeederCase({}, {}, longer).settled_bed_key());
  EXPECT_EQ(io::settled_bed_path(a, "/c"), io::settled_bed_path(FeederCase({}, {}, longer), "/c"));
}

// The dem: section of the daemon's config.
class DemConfig : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afsd-dem-config-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    fs::copy(fs::path(AFSD_SOURCE_DIR) / "config" / "powders", dir_ / "powders", fs::copy_options::recursive);
    std::ifstream in(fs::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml");
    shipped_.assign(std::istreambuf_iterator<char>(in), {});
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string load_error(const std::string& from, const std::string& to) {
    std::string text = shipped_;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(dir_ / "c.yaml") << text;
    try {
      afsd::config::load_feeder_config(dir_ / "c.yaml");
    } catch (const afsd::config::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
  std::string shipped_;
};

TEST_F(DemConfig, ShippedSectionLoadsIntoTheCase) {
  const auto c = afsd::config::load_feeder_config(fs::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml");
  EXPECT_EQ(c.dem.mode, afsd::config::DemMode::kThread);
  const FeederCase f = io::feeder_case_from_config(c);
  EXPECT_DOUBLE_EQ(f.rig().funnel_inner_diameter_mm, c.geometry.funnel_inner_diameter_mm);
  EXPECT_DOUBLE_EQ(f.rig().pitch_mm, c.geometry.pitch_mm);
  EXPECT_DOUBLE_EQ(f.powder().material.density_kg_m3, c.powder.physics.density_kg_m3);
  EXPECT_DOUBLE_EQ(f.powder().d50_mm, c.powder.physics.particle_size_mm);
  EXPECT_DOUBLE_EQ(f.settings().phi_jam, 0.6);
}

TEST_F(DemConfig, BadKeysAreRefusedWithFileLineAndRange) {
  EXPECT_NE(load_error("  mode: thread", "  mode: threads").find("dem.mode"), std::string::npos);
  const std::string fill = load_error("  fill_height_mm: 28.0", "  fill_height_mm: 3.0");
  EXPECT_NE(fill.find("dem.fill_height_mm"), std::string::npos) << fill;
  EXPECT_NE(fill.find("screw_bottom_above_outlet_mm"), std::string::npos) << fill;
  const std::string transient = load_error("  transient_s: 0.1", "  transient_s: 0.6");
  EXPECT_NE(transient.find("dem.transient_s"), std::string::npos) << transient;
  EXPECT_NE(transient.find("c.yaml:"), std::string::npos) << transient;
  EXPECT_NE(load_error("  phi_jam: 0.6", "  phi_jam: 0.9").find("dem.phi_jam"), std::string::npos);
  EXPECT_NE(load_error("  threads: 1 ", "  threads: 0 ").find("dem.threads"), std::string::npos);
  EXPECT_NE(load_error("  blade_turns: 2.0", "  blade_turns: 2.0\n  blade_turn: 3").find("blade_turn"), std::string::npos);
}

TEST_F(DemConfig, CalibrationMinPointsPerBranchIsValidated) {
  const auto c = afsd::config::load_feeder_config(fs::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml");
  EXPECT_EQ(c.dem.calibration_min_points_per_branch, 3u);
  const std::string zero =
      load_error("  calibration_min_points_per_branch: 3", "  calibration_min_points_per_branch: 0");
  EXPECT_NE(zero.find("dem.calibration_min_points_per_branch"), std::string::npos) << zero;
  EXPECT_NE(zero.find("allowed 1 <= value <= 100000"), std::string::npos) << zero;
  const std::string fraction =
      load_error("  calibration_min_points_per_branch: 3", "  calibration_min_points_per_branch: 2.5");
  EXPECT_NE(fraction.find("not an integer"), std::string::npos) << fraction;
}

}  // namespace
