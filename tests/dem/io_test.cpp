// Files: STL round trips, checkpoint errors, the ParaView time series read back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "models/dem/engine.hpp"
#include "models/dem/io/checkpoint.hpp"
#include "models/dem/io/stl.hpp"
#include "models/dem/io/vtk.hpp"
#include "tests/support/paraview_files.hpp"

namespace afsd::dem {
namespace {

std::filesystem::path temp_dir() {
  auto dir = std::filesystem::temp_directory_path() /
             ("afsd-dem-io-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  return dir;
}

TriangleMesh tetrahedron() {
  TriangleMesh m;
  m.vertices_m = {{0, 0, 0}, {1e-3, 0, 0}, {0, 2e-3, 0}, {0.25e-3, 0.5e-3, 3e-3}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  return m;
}

void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b, double tol) {
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  ASSERT_EQ(a.vertices_m.size(), b.vertices_m.size());  // shared vertices merged again on reading
  for (std::size_t t = 0; t < a.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_LT(norm(a.vertices_m[a.triangles[t][c]] - b.vertices_m[b.triangles[t][c]]), tol);
    }
  }
}

TEST(DemIo, StlBinaryRoundTrip) {
  const auto path = (temp_dir() / "tet.stl").string();
  io::write_stl_binary(path, tetrahedron(), 1e3);  // written in mm
  expect_same_mesh(io::read_stl(path, 1e-3), tetrahedron(), 1e-9);
  EXPECT_EQ(std::filesystem::file_size(path), 84u + 50u * 4u);
}

TEST(DemIo, StlAsciiRoundTrip) {
  const auto path = (temp_dir() / "tet.stl").string();
  io::write_stl_ascii(path, tetrahedron(), "tet");
  expect_same_mesh(io::read_stl(path, 1.0), tetrahedron(), 1e-15);
}

TEST(DemIo, StlErrorsNameTheFile) {
  const auto path = (temp_dir() / "bad.stl").string();
  std::ofstream(path)
      << "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n endloop\n endfacet\n";
  try {
    io::read_stl(path, 1.0);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("facet 1 has 2 vertices"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::read_stl((temp_dir() / "missing.stl").string(), 1.0), std::runtime_error);
}

TEST(DemIo, WorldMeshFollowsTheWallPose) {
  WallMotion m;
  m.rotation_axis = {0, 0, 1};
  m.omega_rad_s = kPi / 2;
  Wall w("tet", tetrahedron(), m);
  w.advance(1.0);  // a quarter turn: x -> y
  const TriangleMesh world = io::world_mesh(w, 1.0);
  EXPECT_LT(norm(world.vertices_m[world.triangles[0][2]] - Vec3{0, 1e-3, 0}), 1e-15);  // vertex 1
}

TEST(DemIo, PvdSeriesIndexesEachSnapshotAtItsTimeWithTheScrewTurned) {
  EngineConfig cfg;
  cfg.min_particle_radius_m = 0.4e-3;
  Engine e(cfg);
  e.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  WallMotion turning;
  turning.omega_rad_s = 200.0;
  const std::size_t screw = e.add_wall(Wall("screw", tetrahedron(), turning));
  for (int k = 0; k < 3; ++k) e.add_particle({{3e-3 * k, 5e-3, 1e-3}, {0.1, 0, 0}, {}, 0.4e-3, 0});
  const auto dir = temp_dir() / "series";
  io::PvdSeries series(dir, "run", 0.01);
  std::vector<double> times;
  for (int k = 0; k < 3; ++k) {
    if (k > 0) e.run(50);
    times.push_back(e.time_s());
    series.write(e, e.time_s());
  }
  const auto entries = test::read_pvd(series.index_path());
  ASSERT_EQ(entries.size(), 3u * 3u);  // particles, floor, screw per snapshot
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const test::PvdEntry& d = entries[k];
    EXPECT_EQ(d.timestep, times[k / 3]) << k;  // exactly: written with 17 digits
    EXPECT_EQ(d.part, static_cast<int>(k % 3));
    ASSERT_TRUE(std::filesystem::exists(dir / d.file)) << d.file;
    const test::Vtu v = test::read_vtu(dir / d.file);
    if (d.part == 0) {
      EXPECT_EQ(d.name, "particles");
      EXPECT_EQ(v.points.size(), e.size());
      EXPECT_EQ(v.cells, e.size());
      for (const char* name : {"radius_m", "id", "velocity_m_s", "angular_velocity_rad_s", "force_n"}) {
        EXPECT_NE(std::find(v.point_arrays.begin(), v.point_arrays.end(), name), v.point_arrays.end()) << name;
      }
    }
  }
  // The floor never moves: one file for all three snapshots. The screw has one per snapshot, and the
  // last one is the mesh turned to the engine's angle.
  EXPECT_EQ(entries[1].file, entries[7].file);
  EXPECT_NE(entries[2].file, entries[8].file);
  const test::Vtu first = test::read_vtu(dir / entries[2].file), last = test::read_vtu(dir / entries[8].file);
  ASSERT_EQ(last.points.size(), 4u);
  ASSERT_EQ(first.points.size(), 4u);
  const double angle = 200.0 * times[2];  // about z through the origin, from 0 at the first snapshot
  EXPECT_NEAR(e.wall(screw).angle_rad(), angle, 1e-12);
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec3 p = first.points[k];
    const Vec3 turned{p.x * std::cos(angle) - p.y * std::sin(angle), p.x * std::sin(angle) + p.y * std::cos(angle),
                      p.z};
    EXPECT_LT(norm(last.points[k] - turned), 1e-10) << k;  // 9 digits in the file
  }
  EXPECT_GT(norm(last.points[1] - first.points[1]), 1e-5);  // it did turn
  std::filesystem::remove_all(dir);
}

std::unique_ptr<Engine> engine_with_walls(int walls) {
  EngineConfig cfg;
  cfg.min_particle_radius_m = 0.4e-3;
  auto e = std::make_unique<Engine>(cfg);
  e->add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  if (walls > 1) e->add_wall(Wall("tube", CylinderGeometry{{0, 0, 0}, {0, 0, 1}, 5e-3}));
  e->add_particle({{0, 0, 1e-3}, {}, {}, 0.4e-3, 0});
  return e;
}

std::string load_error(Engine& e, const std::string& bytes) {
  std::stringstream in(bytes);
  try {
    io::load_checkpoint(e, in, "cp.bin");
  } catch (const io::CheckpointError& err) {
    return err.what();
  }
  return "";
}

TEST(DemIo, CheckpointMismatchesAreClearErrors) {
  auto src = engine_with_walls(2);
  src->run(10);
  std::stringstream out;
  io::save_checkpoint(*src, out);
  const std::string bytes = out.str();

  auto fewer = engine_with_walls(1);
  EXPECT_EQ(load_error(*fewer, bytes), "cp.bin: written for 2 walls, the case has 1");
  EXPECT_EQ(load_error(*fewer, "not a checkpoint at all"), "cp.bin: not an afsd-dem checkpoint (bad magic)");
  std::string newer = bytes;
  newer[8] = 3;  // version field
  EXPECT_EQ(load_error(*fewer, newer), "cp.bin: checkpoint format version 3, this build reads version 2");
  auto same = engine_with_walls(2);
  EXPECT_NE(load_error(*same, bytes.substr(0, bytes.size() / 2)).find("truncated"), std::string::npos);
  EngineConfig other_dt;
  other_dt.dt_s = 1e-7;
  Engine e(other_dt);
  e.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  e.add_wall(Wall("tube", CylinderGeometry{{0, 0, 0}, {0, 0, 1}, 5e-3}));
  EXPECT_NE(load_error(e, bytes).find("time step"), std::string::npos);
  EXPECT_EQ(load_error(*same, bytes), "");
  EXPECT_EQ(same->size(), 1u);
}

// Two particles with values found nowhere else in the file, and the bounds they keep.
std::unique_ptr<Engine> engine_with_two_particles() {
  auto e = engine_with_walls(2);
  e->add_particle({{1.25e-3, 0.5e-3, 2.5e-3}, {0.0, 0.0123, 0.0}, {0.0, 0.0, 3.5}, 0.45e-3, 0});
  return e;
}

io::ParticleBounds two_particle_bounds() {
  io::ParticleBounds b;
  b.min_radius_m = 0.4e-3;
  b.max_radius_m = 0.45e-3;
  b.domain_min_m = {-5e-3, -5e-3, 0.0};
  b.domain_max_m = {5e-3, 5e-3, 10e-3};
  return b;
}

// The checkpoint of engine_with_two_particles() with the first occurrence of `from` (a value of
// particle 1: its arrays come first in the file) replaced by `to`.
std::string two_particles_with(double from, double to) {
  std::stringstream out;
  io::save_checkpoint(*engine_with_two_particles(), out);
  std::string bytes = out.str();
  const std::string needle(reinterpret_cast<const char*>(&from), sizeof from);
  const std::size_t at = bytes.find(needle);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) bytes.replace(at, sizeof to, reinterpret_cast<const char*>(&to), sizeof to);
  return bytes;
}

std::string bounded_load_error(const std::string& bytes) {
  auto e = engine_with_walls(2);
  std::stringstream in(bytes);
  try {
    io::load_checkpoint(*e, in, "cp.bin", two_particle_bounds());
  } catch (const io::CheckpointError& err) {
    return err.what();
  }
  return "";
}

TEST(DemIo, CheckpointParticlesWithinTheBoundsLoad) {
  EXPECT_EQ(bounded_load_error(two_particles_with(0.0123, 0.0123)), "");
}

TEST(DemIo, CheckpointRefusesAPositionThatIsNotFinite) {
  EXPECT_EQ(bounded_load_error(two_particles_with(1.25e-3, std::nan(""))),
            "cp.bin: particle 1: position (nan, 0.00050000000000000001, 0.0025000000000000001) m is not finite");
}

TEST(DemIo, CheckpointRefusesAVelocityThatIsNotFinite) {
  EXPECT_EQ(bounded_load_error(two_particles_with(0.0123, std::numeric_limits<double>::infinity())),
            "cp.bin: particle 1: velocity (0, inf, 0) m/s is not finite");
  EXPECT_EQ(bounded_load_error(two_particles_with(3.5, -std::numeric_limits<double>::infinity())),
            "cp.bin: particle 1: angular velocity (0, 0, -inf) rad/s is not finite");
}

TEST(DemIo, CheckpointRefusesARadiusThatIsNotPositive) {
  EXPECT_EQ(bounded_load_error(two_particles_with(0.45e-3, 0.0)), "cp.bin: particle 1: radius 0 m is not > 0");
  EXPECT_EQ(bounded_load_error(two_particles_with(0.45e-3, -0.45e-3)),
            "cp.bin: particle 1: radius -0.00044999999999999999 m is not > 0");
}

TEST(DemIo, CheckpointRefusesARadiusOutsideTheSizeDistribution) {
  EXPECT_EQ(bounded_load_error(two_particles_with(0.45e-3, 0.6e-3)),
            "cp.bin: particle 1: radius 0.00059999999999999995 m is outside the case's size distribution "
            "[0.00040000000000000002, 0.00044999999999999999] m");
}

TEST(DemIo, CheckpointRefusesADensityThatIsNotPositive) {
  const double mass_kg = engine_with_two_particles()->mass_kg(1);
  const std::string error = bounded_load_error(two_particles_with(mass_kg, -mass_kg));
  EXPECT_EQ(error.rfind("cp.bin: particle 1: density -", 0), 0u) << error;
  EXPECT_NE(error.find("kg/m^3 (mass -"), std::string::npos) << error;
}

TEST(DemIo, CheckpointRefusesAParticleOutsideTheDomain) {
  EXPECT_EQ(bounded_load_error(two_particles_with(2.5e-3, 12e-3)),
            "cp.bin: particle 1: position (0.00125, 0.00050000000000000001, 0.012) m is outside the case's domain "
            "(-0.0050000000000000001, -0.0050000000000000001, 0) to (0.0050000000000000001, 0.0050000000000000001, "
            "0.01) m");
}

// tests/fuzz/fuzz_dem_checkpoint's first finding: a damaged array length (here 2^31 - 1 doubles,
// 16 GiB, under the plausibility bound) in a file of a few kilobytes was allocated in full before
// the read found the file short. Now it is the truncation it is, at the cost of one chunk.
TEST(DemIo, DamagedArrayLengthIsTruncationNotAGiantAllocation) {
  auto src = engine_with_walls(1);
  std::stringstream out;
  io::save_checkpoint(*src, out);
  std::string bytes = out.str();
  // The first particle array's length: after magic, version, byte order, the material, time step,
  // skin, gravity, the wall "floor" (name, kind, primitives, material), step and next id.
  const std::size_t at = 8 + 4 + 4 + 8 + sizeof(Material) + 8 + 8 + sizeof(Vec3) + 8 + (8 + 5 + 8 + 8 + 8) + 8 + 8;
  std::uint64_t particles = 0;
  std::memcpy(&particles, bytes.data() + at, sizeof particles);
  ASSERT_EQ(particles, 1u);
  std::uint64_t huge = (std::uint64_t{1} << 31) - 1;
  bytes.replace(at, sizeof huge, reinterpret_cast<const char*>(&huge), sizeof huge);
  auto same = engine_with_walls(1);
  EXPECT_NE(load_error(*same, bytes).find("truncated while reading particle arrays"), std::string::npos);
}

// fuzz_dem_checkpoint's second finding: the wall list's offsets were checked only at the end, so a
// damaged offset of the first particle made the first step read past the list's entries.
TEST(DemIo, WallListOffsetsOutOfOrderAreRefused) {
  EngineConfig cfg;
  cfg.min_particle_radius_m = 0.4e-3;
  Engine src(cfg);
  src.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  src.add_particle({{-1e-3, 0, 0.39e-3}, {}, {}, 0.4e-3, 0});  // both on the floor, apart
  src.add_particle({{1e-3, 0, 0.39e-3}, {}, {}, 0.4e-3, 0});
  src.run(1);
  std::stringstream out;
  io::save_checkpoint(src, out);
  std::string bytes = out.str();
  // The wall offsets: length 3, then 0, 1, 2 (one floor entry per particle).
  const std::uint64_t three = 3;
  const std::uint32_t offsets[3] = {0, 1, 2};
  std::string pattern(reinterpret_cast<const char*>(&three), sizeof three);
  pattern.append(reinterpret_cast<const char*>(offsets), sizeof offsets);
  const auto at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(bytes.find(pattern, at + 1), std::string::npos);
  const std::uint32_t past_the_entries = 5;
  bytes.replace(at + sizeof three + sizeof(std::uint32_t), sizeof past_the_entries,
                reinterpret_cast<const char*>(&past_the_entries), sizeof past_the_entries);
  Engine same(cfg);
  same.add_wall(Wall("floor", PlaneGeometry{{0, 0, 0}, {0, 0, 1}}));
  EXPECT_EQ(load_error(same, bytes), "cp.bin: inconsistent wall list");
}

}  // namespace
}  // namespace afsd::dem
