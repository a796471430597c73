// Loading and validating the YAML configuration: the shipped files load, and each kind of bad file
// is refused with its own error naming the file, the line, the key and the allowed range.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "config/feeder_config.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tests/support/config_files.hpp"

namespace afsd::config {
namespace {

namespace fs = std::filesystem;

using ConfigFiles = test::ConfigFiles;

TEST_F(ConfigFiles, ShippedConfigLoads) {
  const FeederConfig c = load_feeder_config(config());
  EXPECT_DOUBLE_EQ(c.geometry.funnel_inner_diameter_mm, 20.0);
  EXPECT_DOUBLE_EQ(c.geometry.blade_diameter_mm, 16.0);
  EXPECT_DOUBLE_EQ(c.geometry.shaft_diameter_mm, 8.0);
  EXPECT_DOUBLE_EQ(c.geometry.pitch_mm, 8.0);
  EXPECT_DOUBLE_EQ(c.geometry.blade_thickness_mm, 2.0);
  EXPECT_DOUBLE_EQ(c.gap_mm, 3.0);
  EXPECT_EQ(c.powder.name, "A");
  EXPECT_EQ(c.can.interface, "sim");
  EXPECT_DOUBLE_EQ(c.control.loop_rate_hz, 500.0);
}

TEST_F(ConfigFiles, ShippedPowdersMatchTables1And4) {
  const PowderConfig a = load_powder(powder("A"));
  const PowderConfig b = load_powder(powder("B"));
  const PowderConfig c = load_powder(powder("C"));
  EXPECT_DOUBLE_EQ(a.physics.particle_size_mm, 0.91);
  EXPECT_DOUBLE_EQ(b.physics.particle_size_mm, 1.25);
  EXPECT_DOUBLE_EQ(c.physics.particle_size_mm, 0.098);
  EXPECT_DOUBLE_EQ(a.physics.density_kg_m3, 2700.0);
  EXPECT_DOUBLE_EQ(b.physics.density_kg_m3, 950.0);
  EXPECT_DOUBLE_EQ(c.physics.density_kg_m3, 2810.0);
  EXPECT_DOUBLE_EQ(a.physics.rf_crit, 5.0);
  EXPECT_DOUBLE_EQ(b.physics.rf_crit, 15.1);
  EXPECT_DOUBLE_EQ(c.physics.rf_crit, 8.8);
}

TEST_F(ConfigFiles, UnknownKeyNamesFileLineAndKey) {
  edit(config(), "  gap_mm: 3.0", "  gap_mm: 3.0\n  gap_in: 3.0");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.file(), config().string());
  EXPECT_EQ(e.key(), "rig.gap_in");
  EXPECT_EQ(e.line(), line_of(config(), "gap_in"));
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, MissingKey) {
  edit(config(), "  pitch_mm: 8.0", "");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.pitch_mm");
  EXPECT_NE(std::string(e.what()).find("missing key"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, WrongType) {
  edit(config(), "gap_mm: 3.0", "gap_mm: three");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.gap_mm");
  EXPECT_EQ(e.line(), line_of(config(), "gap_mm: three"));
  EXPECT_NE(std::string(e.what()).find("not a number"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("allowed"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, ListWhereValueExpected) {
  edit(config(), "omega_max_rpm: 120.0", "omega_max_rpm: [1, 2]");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "control.omega_max_rpm");
  EXPECT_NE(std::string(e.what()).find("single value"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, OutOfRangeGivesTheAllowedRange) {
  edit(config(), "loop_rate_hz: 500.0", "loop_rate_hz: 5000");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "control.loop_rate_hz");
  EXPECT_EQ(e.line(), line_of(config(), "loop_rate_hz"));
  EXPECT_NE(std::string(e.what()).find("allowed 10 <= value <= 1000 Hz"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, IntegerOutOfRange) {
  edit(config(), "node_id: 1 ", "node_id: 128 ");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "drives.screw.node_id");
  EXPECT_NE(std::string(e.what()).find("1 <= value <= 127"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, DuplicateNodeIds) {
  edit(config(), "node_id: 2 ", "node_id: 1 ");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "drives.traverse.node_id");
  EXPECT_NE(std::string(e.what()).find("distinct"), std::string::npos) << e.what();
}

// Two lines for one key: yaml-cpp keeps both and a lookup finds the first, so the value in force
// would be the one the engineer did not edit last. Refused, naming both lines.
TEST_F(ConfigFiles, KeyGivenTwiceNamesBothLines) {
  edit(config(), "  jam_margin_fraction: 0.2", "  jam_margin_fraction: 0.2\n  jam_margin_fraction: 0.5");
  const ConfigError e = expect_error();
  const int first = line_of(config(), "jam_margin_fraction: 0.2");
  const int second = line_of(config(), "jam_margin_fraction: 0.5");
  EXPECT_EQ(e.key(), "control.jam_margin_fraction");
  EXPECT_EQ(e.line(), second);
  EXPECT_NE(std::string(e.what()).find("given twice: first at " + config().string() + ":" + std::to_string(first) +
                                       ", again at " + config().string() + ":" + std::to_string(second)),
            std::string::npos)
      << e.what();
}

TEST_F(ConfigFiles, SectionGivenTwiceIsRefused) {
  edit(config(), "control:", "control:\n  omega_max_rpm: 100.0\ncontrol:");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "control");
  EXPECT_NE(std::string(e.what()).find("given twice"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, QuotedNumberIsRefusedWithTheRange) {
  edit(config(), "jam_margin_fraction: 0.2", "jam_margin_fraction: \"0.2\"");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "control.jam_margin_fraction");
  EXPECT_EQ(e.line(), line_of(config(), "jam_margin_fraction"));
  EXPECT_NE(std::string(e.what()).find("\"0.2\" is quoted text, not a number"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("allowed"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, QuotedIntegerAndBooleanAreRefused) {
  edit(config(), "node_id: 1 ", "node_id: '1' ");
  ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "drives.screw.node_id");
  EXPECT_NE(std::string(e.what()).find("\"1\" is quoted text, not an integer"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("1 <= value <= 127"), std::string::npos) << e.what();

  edit(config(), "node_id: '1' ", "node_id: 1 ");
  edit(config(), "clean_shm_on_start: true", "clean_shm_on_start: \"true\"");
  e = expect_error();
  EXPECT_NE(std::string(e.what()).find("clean_shm_on_start: \"true\" is quoted text, not a boolean"), std::string::npos)
      << e.what();
}

TEST_F(ConfigFiles, PowderKeyGivenTwiceOrQuotedIsRefused) {
  edit(powder("A"), "rf_crit: 5.0", "rf_crit: 5.0\nrf_crit: 6.0");
  try {
    load_powder(powder("A"));
    ADD_FAILURE() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "rf_crit");
    EXPECT_EQ(e.file(), powder("A").string());
    EXPECT_EQ(e.line(), line_of(powder("A"), "rf_crit: 6.0"));
    EXPECT_NE(std::string(e.what()).find("first at " + powder("A").string() + ":" +
                                         std::to_string(line_of(powder("A"), "rf_crit: 5.0"))),
              std::string::npos)
        << e.what();
  }
  edit(powder("A"), "rf_crit: 5.0\nrf_crit: 6.0", "rf_crit: \"5.0\"");
  try {
    load_powder(powder("A"));
    ADD_FAILURE() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "rf_crit");
    EXPECT_NE(std::string(e.what()).find("quoted text, not a number"), std::string::npos) << e.what();
  }
}

TEST_F(ConfigFiles, ShaftWiderThanBlade) {
  edit(config(), "shaft_diameter_mm: 8.0", "shaft_diameter_mm: 17.0");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.shaft_diameter_mm");
  EXPECT_EQ(e.line(), line_of(config(), "shaft_diameter_mm"));
  EXPECT_NE(std::string(e.what()).find("smaller than blade_diameter_mm"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, BladeWiderThanFunnel) {
  edit(config(), "blade_diameter_mm: 16.0", "blade_diameter_mm: 21.0");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.blade_diameter_mm");
  EXPECT_NE(std::string(e.what()).find("must not exceed funnel_inner_diameter_mm"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, BladeThickerThanPitch) {
  edit(config(), "blade_thickness_mm: 2.0", "blade_thickness_mm: 8.0");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.blade_thickness_mm");
}

TEST_F(ConfigFiles, GapAtOrBelowParticleSize) {
  edit(config(), "gap_mm: 3.0", "gap_mm: 0.91");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.gap_mm");
  EXPECT_EQ(e.file(), config().string());
  EXPECT_EQ(e.line(), line_of(config(), "gap_mm"));
  EXPECT_NE(std::string(e.what()).find("must exceed the particle size d50_mm 0.91"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, UnknownPowder) {
  edit(config(), "powder: A", "powder: Q");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "powder");
  EXPECT_NE(std::string(e.what()).find("Q.yaml"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, BadPowderFileIsReportedThroughTheConfig) {
  edit(powder("A"), "rf_crit: 5.0", "rf_crit: -1");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "powder");
  EXPECT_NE(std::string(e.what()).find("rf_crit: -1 is out of range"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, PowderSizesOutOfOrder) {
  edit(powder("B"), "d10_mm: 1.04", "d10_mm: 1.3");
  try {
    load_powder(powder("B"));
    FAIL() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "d50_mm");
    EXPECT_EQ(e.file(), powder("B").string());
  }
}

TEST_F(ConfigFiles, YamlSyntaxErrorHasALine) {
  edit(config(), "rig:", "rig: [");
  const ConfigError e = expect_error();
  EXPECT_GT(e.line(), 0);
  EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, MissingFile) {
  fs::remove(config());
  const ConfigError e = expect_error();
  EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
}

TEST(PowderLookup, NamesResolveBesideTheConfigAndPathsStayPaths) {
  EXPECT_EQ(resolve_powder("/etc/afsd/afsd-feeder.yaml", "B"), fs::path("/etc/afsd/powders/B.yaml"));
  EXPECT_EQ(resolve_powder("/etc/afsd/afsd-feeder.yaml", "./mine.yaml"), fs::path("./mine.yaml"));
  EXPECT_EQ(resolve_powder("/etc/afsd/afsd-feeder.yaml", "mine.yaml"), fs::path("mine.yaml"));
}

}  // namespace
}  // namespace afsd::config
