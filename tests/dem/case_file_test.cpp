// Case files: a good case builds its engine; mistakes are reported with file, line, key and range.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "models/dem/io/case_file.hpp"
#include "models/dem/io/stl.hpp"
#include "models/yaml/yaml_reader.hpp"

namespace afsd::dem {
namespace {

std::string write_case(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "afsd-dem-case-test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

const char* kGood = R"(duration_s: 0.01
engine:
  rayleigh_fraction: 0.2
  skin_mm: 0.1
material:
  rolling_friction: 0.3
particles:
  sizes: powder_a
  insert:
    base_center_mm: "0 0 1"
    axis: "0 0 1"
    radius_mm: 4
    height_mm: 8
    count: 50
    seed: 3
walls:
  floor:
    type: plane
    point_mm: "0 0 0"
    normal: "0 0 1"
  funnel:
    type: cylinder
    point_mm: "0 0 0"
    axis: "0 0 1"
    radius_mm: 5
    axial_min_mm: 2
  plate:
    type: stl
    file: plate.stl
    unit_m: 0.001
    motion:
      rpm: 30
      axis: "0 0 1"
      velocity_mm_s: "10 0 0"
)";

TEST(DemCaseFile, GoodCaseBuildsItsEngine) {
  TriangleMesh plate;
  plate.vertices_m = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}};
  plate.triangles = {{0, 1, 2}};
  const auto path = write_case("good.yaml", kGood);
  io::write_stl_binary((std::filesystem::path(path).parent_path() / "plate.stl").string(), plate);
  const io::Case c = io::load_case(path);
  EXPECT_EQ(c.walls.size(), 3u);
  EXPECT_EQ(c.walls[1].name(), "funnel");
  EXPECT_DOUBLE_EQ(std::get<CylinderGeometry>(c.walls[1].geometry()).axial_min_m, 2e-3);
  EXPECT_NEAR(c.walls[2].motion().omega_rad_s, 30 * 2 * kPi / 60, 1e-12);
  EXPECT_NEAR(std::get<TriangleMesh>(c.walls[2].geometry()).vertices_m[1].x, 5e-3, 1e-12);
  EXPECT_DOUBLE_EQ(c.engine.materials[0].rolling_friction, 0.3);
  EXPECT_DOUBLE_EQ(c.engine.materials[0].friction, 0.5);  // Table 2 default kept
  auto e = io::build_engine(c, 1);
  EXPECT_EQ(e->size(), 50u);
  EXPECT_EQ(e->wall_count(), 3u);
  e->run(10);
}

std::string error_of(const std::string& text) {
  try {
    io::load_case(write_case("bad.yaml", text));
  } catch (const config::ConfigError& err) {
    return err.what();
  }
  return "";
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(DemCaseFile, MistakesNameFileLineKeyAndRange) {
  const std::string file = (std::filesystem::temp_directory_path() / "afsd-dem-case-test" / "bad.yaml").string();
  EXPECT_EQ(error_of(with("skin_mm: 0.1", "skin_mm: -1")),
            file + ":4: engine.skin_mm: -1 is out of range; allowed 0 < value <= 100 mm");
  EXPECT_EQ(error_of(with("radius_mm: 5", "radius_mm: five")),
            file + ":25: walls.funnel.radius_mm: 'five' is not a number; allowed 0 < value <= 10000 mm");
  EXPECT_EQ(error_of(with("normal: \"0 0 1\"", "normal: \"0 1\"")),
            file + ":20: walls.floor.normal: '0 1' is not three numbers 'x y z'");
  EXPECT_EQ(error_of(with("type: plane", "type: sphere")),
            file + ":18: walls.floor.type: 'sphere' is not one of: plane, cylinder, stl");
  EXPECT_NE(error_of(with("seed: 3", "seed: 3\n    colour: red")).find(":16: particles.insert.colour: unknown key"),
            std::string::npos);
  EXPECT_EQ(error_of(with("    count: 50\n", "")),
            file + ":10: particles.insert.count: give exactly one of count and mass_g");
  EXPECT_EQ(error_of(with("sizes: powder_a", "sizes: mono")), file + ":8: particles.diameter_mm: missing key");
  EXPECT_EQ(error_of("duration_s: [1, 2]\n"), file + ":1: duration_s: must be a single value, not a list or mapping");
}

TEST(DemCaseFile, KeyGivenTwiceOrQuotedNumberIsRefused) {
  const std::string file = (std::filesystem::temp_directory_path() / "afsd-dem-case-test" / "bad.yaml").string();
  EXPECT_EQ(
      error_of(with("radius_mm: 5", "radius_mm: 5\n    radius_mm: 6")),
      file + ":26: walls.funnel.radius_mm: given twice: first at " + file + ":25, again at " + file + ":26; keep one");
  // Two walls of one name: the second would silently replace nothing and vanish.
  EXPECT_EQ(error_of(with("  funnel:\n", "  floor:\n")),
            file + ":21: walls.floor: given twice: first at " + file + ":17, again at " + file + ":21; keep one");
  EXPECT_EQ(error_of(with("radius_mm: 5", "radius_mm: \"5\"")),
            file +
                ":25: walls.funnel.radius_mm: \"5\" is quoted text, not a number (write it without quotes); "
                "allowed 0 < value <= 10000 mm");
}

}  // namespace
}  // namespace afsd::dem
