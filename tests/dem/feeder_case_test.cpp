// The feeder case without running it: geometry, validation, the settled-bed key, the dem: config.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "config/dem_case.hpp"
#include "config/feeder_config.hpp"
#include "models/dem/feeder_case.hpp"
#include "models/dem/io/feeder_cache.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tests/support/yaml_edit.hpp"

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
  for (const TriangleMesh& m : {FeederCase({}, {}, {}).screw_mesh(), FeederCase({}, {}, {}).funnel_mesh(),
                                FeederCase(contracting, {}, {}).funnel_mesh()}) {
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
    // Above the outer wall only the inner wall is left.
    if (v.z > FeederCase::kOuterWallHeight_mm * 1e-3 + 1e-9) rho_top = std::max(rho_top, rho(v));
  }
  EXPECT_NEAR(rho_outlet, 6e-3, 1e-9);
  EXPECT_NEAR(rho_top, 10e-3, 1e-9);
  // Cell I's 18 mm disc would reach outside the cone: its equivalent keeps 1 mm to the wall at the outlet.
  EXPECT_NEAR(c.cell_1(3.0).radius_m, 5e-3, 1e-12);
  EXPECT_NEAR(FeederCase({}, {}, {}).cell_1(3.0).radius_m, 9e-3, 1e-12);
}

// On the rig the gap is set with feeler gauges between the funnel's flat bottom face and the base:
// the mesh has that face (D_i to D_i + 2 t_w at z = 0) and the base lies the gap below it.
TEST(FeederCase, BottomFaceIsInTheMeshAndTheGapIsMeasuredFromIt) {
  FeederRig rig;
  rig.funnel_wall_thickness_mm = 3.0;
  const FeederCase c(rig, {}, {});
  const TriangleMesh m = c.funnel_mesh();
  // A point under the face, 0.4 mm below it halfway across: its closest funnel point is on the face.
  const Vec3 below{0.0, 11.5e-3, -0.4e-3};
  double best = 1.0;
  Vec3 closest;
  for (const auto& t : m.triangles) {
    const ClosestPoint cp =
        closest_point_on_triangle(below, m.vertices_m[t[0]], m.vertices_m[t[1]], m.vertices_m[t[2]]);
    const double d = norm(cp.point - below);
    if (d < best) {
      best = d;
      closest = cp.point;
    }
  }
  EXPECT_NEAR(best, 0.4e-3, 1e-6);
  EXPECT_NEAR(closest.z, 0.0, 1e-12);
  double rho_face_max = 0.0;
  for (const auto& v : m.vertices_m) {
    if (std::abs(v.z) < 1e-12) rho_face_max = std::max(rho_face_max, rho(v));
  }
  EXPECT_NEAR(rho_face_max, 13e-3, 1e-9);  // D_i / 2 + t_w
  const auto e = c.make_engine(1.5);
  EXPECT_DOUBLE_EQ(std::get<PlaneGeometry>(e->wall(FeederCase::kBaseWall).geometry()).point_m.z, -1.5e-3);
  EXPECT_EQ(e->wall(FeederCase::kFunnelWall).geometry().index(), 2u);  // the face and walls as one mesh
}

TEST(FeederCase, CellTwoFreeVolumeIsTheCellLessTheScrew) {
  const FeederCase c({}, {}, {});
  // 18 x 8 mm cell: 2035.75 mm^3; shaft 8 mm across over 8 mm: 402.12; blade 2 mm thick from 4 to
  // 8 mm radius, one pitch in the cell: pi (64 - 16) 2 = 301.59.
  EXPECT_NEAR(c.cell_2().volume_m3() * 1e9, 2035.75, 0.01);
  EXPECT_NEAR(c.cell_2_free_volume_m3() * 1e9, 2035.75 - 402.12 - 301.59, 0.02);
}

// Deposited powder rides the base out from under the face and away downstream; nothing is taken
// out at the sides of the outlet. Particles placed on the base under the face and beside the funnel
// are all delivered (counted once, where they leave the footprint downstream) and removed.
TEST(FeederCase, PowderUnderTheFaceIsCarriedOffByTheBaseNotRemovedAtTheSides) {
  FeederSettings s;
  s.duration_s = 0.6;
  s.transient_s = 0.001;
  s.until_steady = false;
  s.steady_window_s = 0.1;
  const FeederCase c({}, {}, s);
  auto e = c.make_engine(2.0);
  const double r = 0.45e-3;
  double mass_kg = 0.0;
  for (const double y_mm : {-16.0, -11.0, 11.0, 16.0}) {  // under the face (|y| 11) and beside the funnel (16)
    ParticleState p;
    p.position_m = {0.0, y_mm * 1e-3, -2e-3 + r};
    p.radius_m = r;
    e->add_particle(p);
    mass_kg += e->config().materials[0].density_kg_m3 * 4.0 / 3.0 * kPi * r * r * r;
  }
  std::size_t least_particles = 99;
  FeederHooks hooks;
  hooks.on_sample = [&](const FeederSample& sample) {
    // At 50 mm/s they pass x = -14 mm (face edge 12 mm + 2 mm) after about 0.28 s; before that none goes.
    if (sample.time_s < 0.2) least_particles = std::min(least_particles, sample.particles);
  };
  const FeederResult out = c.run(*e, {50.0, 0.0, 2.0}, hooks);
  EXPECT_EQ(least_particles, 4u);
  EXPECT_EQ(out.particles, 0u);
  EXPECT_NEAR(out.outflow_g, mass_kg * 1e3, 1e-9);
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
  s.transient_s = 2.0;
  EXPECT_NE(message({}, s).find("transient_s"), std::string::npos);
  FeederSettings window;
  window.steady_window_s = 0.8;  // two windows do not fit in 1.5 - 0.1 s
  EXPECT_NE(message({}, window).find("steady_window_s"), std::string::npos);
  FeederRig no_wall;
  no_wall.funnel_wall_thickness_mm = 0.0;
  EXPECT_NE(message(no_wall).find("funnel_wall_thickness_mm"), std::string::npos);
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
  }
  void TearDown() override { fs::remove_all(dir_); }
  // The error of the shipped config with `dotted_key` set to `value`; "" when it loads.
  template <typename T>
  std::string load_error(const std::string& dotted_key, const T& value) {
    YAML::Node config = afsd::test::shipped_config_yaml();
    afsd::test::set_key(config, dotted_key, value);
    afsd::test::write_yaml(dir_ / "c.yaml", config);
    try {
      afsd::config::load_feeder_config(dir_ / "c.yaml");
    } catch (const afsd::config::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(DemConfig, ShippedSectionLoadsIntoTheCase) {
  const auto c = afsd::config::load_feeder_config(fs::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml");
  EXPECT_EQ(c.dem.mode, afsd::config::DemMode::kThread);
  const FeederCase f = afsd::config::feeder_case_from_config(c);
  EXPECT_DOUBLE_EQ(f.rig().funnel_inner_diameter_mm, c.geometry.funnel_inner_diameter_mm);
  EXPECT_DOUBLE_EQ(f.rig().pitch_mm, c.geometry.pitch_mm);
  EXPECT_DOUBLE_EQ(f.powder().material.density_kg_m3, c.powder.physics.density_kg_m3);
  EXPECT_DOUBLE_EQ(f.powder().d50_mm, c.powder.physics.particle_size_mm);
  EXPECT_DOUBLE_EQ(f.settings().phi_jam, 0.6);
}

// A powder too fine for the case at its real size is refused before anything is poured, naming the
// key; powder A's shipped case is far inside the budget (the points of docs/dem-feeder-validation.md
// hold 8,000-10,000 particles).
TEST_F(DemConfig, ABedNeedingMoreThanMaxBedParticlesIsRefusedBeforePouring) {
  const auto shipped = afsd::config::load_feeder_config(fs::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml");
  const FeederCase a = afsd::config::feeder_case_from_config(shipped);
  EXPECT_GT(a.estimated_bed_particles(), 8000.0);
  EXPECT_LT(a.estimated_bed_particles(), 20000.0);
  EXPECT_EQ(a.settings().max_bed_particles, 100000u);
  const FeederCase c = afsd::config::feeder_case_from_config(afsd::config::with_powder(shipped, "C"));
  EXPECT_GT(c.estimated_bed_particles(), 1e6);  // D50 0.098 mm
  const auto engine = c.make_engine(0.0);
  try {
    c.settle(*engine);
    ADD_FAILURE() << "powder C's bed was poured";
  } catch (const BedTooLarge& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("dem.max_bed_particles 100000"), std::string::npos) << what;
    EXPECT_NE(what.find("powder C"), std::string::npos) << what;
  }
  EXPECT_EQ(engine->size(), 0u);
  EXPECT_NE(load_error("dem.max_bed_particles", 10).find("dem.max_bed_particles"), std::string::npos);
}

TEST_F(DemConfig, BadKeysAreRefusedWithFileLineAndRange) {
  EXPECT_NE(load_error("dem.mode", "threads").find("dem.mode"), std::string::npos);
  const std::string fill = load_error("dem.fill_height_mm", 3.0);
  EXPECT_NE(fill.find("dem.fill_height_mm"), std::string::npos) << fill;
  EXPECT_NE(fill.find("screw_bottom_above_outlet_mm"), std::string::npos) << fill;
  const std::string transient = load_error("dem.transient_s", 1.6);
  EXPECT_NE(transient.find("dem.transient_s"), std::string::npos) << transient;
  EXPECT_NE(transient.find("c.yaml:"), std::string::npos) << transient;
  EXPECT_NE(load_error("dem.phi_jam", 0.9).find("dem.phi_jam"), std::string::npos);
  EXPECT_NE(load_error("dem.threads", 0).find("dem.threads"), std::string::npos);
  EXPECT_NE(load_error("dem.blade_turn", 3).find("blade_turn"), std::string::npos);
  const std::string window = load_error("dem.steady_window_s", 0.8);
  EXPECT_NE(window.find("dem.steady_window_s"), std::string::npos) << window;
  EXPECT_NE(window.find("0.7"), std::string::npos) << window;  // (1.5 - 0.1) / 2
  EXPECT_NE(load_error("dem.funnel_wall_thickness_mm", 0).find("dem.funnel_wall_thickness_mm"), std::string::npos);
  EXPECT_NE(load_error("dem.until_steady", 3).find("dem.until_steady"), std::string::npos);
}

TEST_F(DemConfig, CalibrationMinPointsPerBranchIsValidated) {
  const auto c = afsd::config::load_feeder_config(fs::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml");
  EXPECT_EQ(c.dem.calibration_min_points_per_branch, 3u);
  const std::string zero = load_error("dem.calibration_min_points_per_branch", 0);
  EXPECT_NE(zero.find("dem.calibration_min_points_per_branch"), std::string::npos) << zero;
  EXPECT_NE(zero.find("allowed 1 <= value <= 100000"), std::string::npos) << zero;
  const std::string fraction = load_error("dem.calibration_min_points_per_branch", 2.5);
  EXPECT_NE(fraction.find("not an integer"), std::string::npos) << fraction;
}

}  // namespace
