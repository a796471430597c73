// Loading and validating the YAML configuration: the shipped files load, and each kind of bad file
// is refused with its own error naming the file, the line, the key and the allowed range.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "config/feeder_config.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tests/support/config_files.hpp"

namespace afsd::config {
namespace {

namespace fs = std::filesystem;

using ConfigFiles = test::ConfigFiles;

// A key given twice and a quoted number are not expressible as edits of a parsed YAML node (a map
// holds a key once, and a value keeps no quotes): these tests edit the text itself.
void edit_text(const fs::path& file, const std::string& from, const std::string& to) {
  std::stringstream text;
  text << std::ifstream(file).rdbuf();
  std::string s = text.str();
  const auto at = s.find(from);
  ASSERT_NE(at, std::string::npos) << file << ": no '" << from << "'";
  s.replace(at, from.size(), to);
  std::ofstream(file) << s;
}

// The 1-based line of `file` that holds `text`, 0 when none does.
int line_with(const fs::path& file, const std::string& text) {
  std::ifstream in(file);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.find(text) != std::string::npos) return n;
  }
  return 0;
}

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
  set("rig.gap_in", 3.0);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.file(), config().string());
  EXPECT_EQ(e.key(), "rig.gap_in");
  EXPECT_EQ(e.line(), line_of("rig.gap_in"));
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, MissingKey) {
  erase("rig.pitch_mm");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.pitch_mm");
  EXPECT_NE(std::string(e.what()).find("missing key"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, WrongType) {
  set("rig.gap_mm", "three");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.gap_mm");
  EXPECT_EQ(e.line(), line_of("rig.gap_mm"));
  EXPECT_NE(std::string(e.what()).find("not a number"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("allowed"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, ListWhereValueExpected) {
  set("control.omega_max_rpm", "[1, 2]");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "control.omega_max_rpm");
  EXPECT_NE(std::string(e.what()).find("single value"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, OutOfRangeGivesTheAllowedRange) {
  set("control.loop_rate_hz", 5000);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "control.loop_rate_hz");
  EXPECT_EQ(e.line(), line_of("control.loop_rate_hz"));
  EXPECT_NE(std::string(e.what()).find("allowed 10 <= value <= 1000 Hz"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, IntegerOutOfRange) {
  set("drives.screw.node_id", 128);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "drives.screw.node_id");
  EXPECT_NE(std::string(e.what()).find("1 <= value <= 127"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, PlausibilityLimitsLoadAndRefuseLimitsBelowWhatTheRigDoes) {
  const FeederConfig c = load_feeder_config(config());
  EXPECT_DOUBLE_EQ(c.plausibility.screw_speed_max_rpm, 300.0);
  EXPECT_DOUBLE_EQ(c.plausibility.traverse_acceleration_max_mm_s2, 2000.0);
  EXPECT_EQ(c.plausibility.implausible_in_a_row_max, 10);
  set("plausibility.screw_speed_max_rpm", 100.0);  // omega_max_rpm is 120
  ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "plausibility.screw_speed_max_rpm");
  EXPECT_NE(std::string(e.what()).find("control.omega_max_rpm"), std::string::npos) << e.what();
  set("plausibility.screw_speed_max_rpm", 300.0);
  set("plausibility.torque_max_percent", 250.0);  // the sim saturates at 300
  e = expect_error();
  EXPECT_EQ(e.key(), "plausibility.torque_max_percent");
  EXPECT_NE(std::string(e.what()).find("simulation.torque_limit_percent"), std::string::npos) << e.what();
  set("plausibility.torque_max_percent", 350.0);
  set("plausibility.implausible_in_a_row_max", 0);
  e = expect_error();
  EXPECT_EQ(e.key(), "plausibility.implausible_in_a_row_max");
  EXPECT_NE(std::string(e.what()).find("1 <= value <= 100000"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, DuplicateNodeIds) {
  set("drives.traverse.node_id", 1);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "drives.traverse.node_id");
  EXPECT_NE(std::string(e.what()).find("distinct"), std::string::npos) << e.what();
}

// Two lines for one key: yaml-cpp keeps both and a lookup finds the first, so the value in force
// would be the one the engineer did not edit last. Refused, naming both lines.
TEST_F(ConfigFiles, KeyGivenTwiceNamesBothLines) {
  edit_text(config(), "  jam_margin_fraction: 0.2", "  jam_margin_fraction: 0.2\n  jam_margin_fraction: 0.5");
  const ConfigError e = expect_error();
  const int first = line_with(config(), "jam_margin_fraction: 0.2");
  const int second = line_with(config(), "jam_margin_fraction: 0.5");
  EXPECT_EQ(e.key(), "control.jam_margin_fraction");
  EXPECT_EQ(e.line(), second);
  EXPECT_NE(std::string(e.what()).find("given twice: first at " + config().string() + ":" + std::to_string(first) +
                                       ", again at " + config().string() + ":" + std::to_string(second)),
            std::string::npos)
      << e.what();
}

TEST_F(ConfigFiles, SectionGivenTwiceIsRefused) {
  edit_text(config(), "control:", "control:\n  omega_max_rpm: 100.0\ncontrol:");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "control");
  EXPECT_NE(std::string(e.what()).find("given twice"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, QuotedNumberIsRefusedWithTheRange) {
  edit_text(config(), "jam_margin_fraction: 0.2", "jam_margin_fraction: \"0.2\"");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "control.jam_margin_fraction");
  EXPECT_EQ(e.line(), line_with(config(), "jam_margin_fraction"));
  EXPECT_NE(std::string(e.what()).find("\"0.2\" is quoted text, not a number"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("allowed"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, QuotedIntegerAndBooleanAreRefused) {
  edit_text(config(), "node_id: 1 ", "node_id: '1' ");
  ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "drives.screw.node_id");
  EXPECT_NE(std::string(e.what()).find("\"1\" is quoted text, not an integer"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("1 <= value <= 127"), std::string::npos) << e.what();

  edit_text(config(), "node_id: '1' ", "node_id: 1 ");
  edit_text(config(), "clean_shm_on_start: true", "clean_shm_on_start: \"true\"");
  e = expect_error();
  EXPECT_NE(std::string(e.what()).find("clean_shm_on_start: \"true\" is quoted text, not a boolean"), std::string::npos)
      << e.what();
}

TEST_F(ConfigFiles, PowderKeyGivenTwiceOrQuotedIsRefused) {
  edit_text(powder("A"), "rf_crit: 5.0", "rf_crit: 5.0\nrf_crit: 6.0");
  try {
    load_powder(powder("A"));
    ADD_FAILURE() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "rf_crit");
    EXPECT_EQ(e.file(), powder("A").string());
    EXPECT_EQ(e.line(), line_with(powder("A"), "rf_crit: 6.0"));
    EXPECT_NE(std::string(e.what()).find("first at " + powder("A").string() + ":" +
                                         std::to_string(line_with(powder("A"), "rf_crit: 5.0"))),
              std::string::npos)
        << e.what();
  }
  edit_text(powder("A"), "rf_crit: 5.0\nrf_crit: 6.0", "rf_crit: \"5.0\"");
  try {
    load_powder(powder("A"));
    ADD_FAILURE() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "rf_crit");
    EXPECT_NE(std::string(e.what()).find("quoted text, not a number"), std::string::npos) << e.what();
  }
}

TEST_F(ConfigFiles, ShaftWiderThanBlade) {
  set("rig.shaft_diameter_mm", 17.0);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.shaft_diameter_mm");
  EXPECT_EQ(e.line(), line_of("rig.shaft_diameter_mm"));
  EXPECT_NE(std::string(e.what()).find("smaller than blade_diameter_mm"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, BladeWiderThanFunnel) {
  set("rig.blade_diameter_mm", 21.0);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.blade_diameter_mm");
  EXPECT_NE(std::string(e.what()).find("must not exceed funnel_inner_diameter_mm"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, BladeThickerThanPitch) {
  set("rig.blade_thickness_mm", 8.0);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.blade_thickness_mm");
}

TEST_F(ConfigFiles, GapAtOrBelowParticleSize) {
  set("rig.gap_mm", 0.91);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "rig.gap_mm");
  EXPECT_EQ(e.file(), config().string());
  EXPECT_EQ(e.line(), line_of("rig.gap_mm"));
  EXPECT_NE(std::string(e.what()).find("must exceed the particle size d50_mm 0.91"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, UnknownPowder) {
  set("powder", "Q");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "powder");
  EXPECT_NE(std::string(e.what()).find("Q.yaml"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, BadPowderFileIsReportedThroughTheConfig) {
  set(powder("A"), "rf_crit", -1);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "powder");
  EXPECT_NE(std::string(e.what()).find("rf_crit: -1 is out of range"), std::string::npos) << e.what();
}

TEST_F(ConfigFiles, PowderSizesOutOfOrder) {
  set(powder("B"), "d10_mm", 1.3);
  try {
    load_powder(powder("B"));
    FAIL() << "loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "d50_mm");
    EXPECT_EQ(e.file(), powder("B").string());
  }
}

TEST_F(ConfigFiles, YamlSyntaxErrorHasALine) {
  // Not expressible as a YAML edit: an unclosed flow sequence appended to the file.
  std::ofstream(config(), std::ios::app) << "rig_extra: [\n";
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

// The recorder: section (docs/recorder.md): the shipped values, the ranges, a relative state_dir.
TEST_F(ConfigFiles, RecorderKeysLoadAndAreValidated) {
  FeederConfig c = load_feeder_config(config());
  EXPECT_DOUBLE_EQ(c.recorder.window_s, 30.0);
  EXPECT_EQ(c.recorder.max_recordings, 20);
  EXPECT_EQ(c.recorder.max_recordings_mb, 512);
  EXPECT_EQ(c.recorder.event_fsync_interval_ms, 100);
  EXPECT_EQ(c.recorder.event_log_rotate_mb, 16);
  EXPECT_EQ(c.recorder.event_log_files, 5);
  EXPECT_EQ(c.recorder.state_dir, "");
  set("recorder.state_dir", "run/state");
  c = load_feeder_config(config());
  EXPECT_EQ(fs::path(c.recorder.state_dir), (config().parent_path() / "run/state").lexically_normal());
  EXPECT_EQ(state_dir(c.recorder), fs::path(c.recorder.state_dir));

  set("recorder.window_s", 0.5);
  ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "recorder.window_s");
  EXPECT_NE(std::string(e.what()).find("allowed"), std::string::npos) << e.what();
  set("recorder.window_s", 30.0);
  set("recorder.event_fsync_interval_ms", 0);
  e = expect_error();
  EXPECT_EQ(e.key(), "recorder.event_fsync_interval_ms");
  set("recorder.event_fsync_interval_ms", 100);
  set("recorder.max_recordings", 0);
  e = expect_error();
  EXPECT_EQ(e.key(), "recorder.max_recordings");
}

// Without recorder.state_dir: systemd's StateDirectory= (the first of a list), then XDG, then HOME.
TEST(RecorderStateDir, FallsBackToSystemdThenXdgThenHome) {
  const RecorderConfig none;
  std::vector<std::pair<std::string, std::optional<std::string>>> saved;
  for (const char* name : {"STATE_DIRECTORY", "XDG_STATE_HOME", "HOME"}) {
    const char* v = std::getenv(name);
    saved.emplace_back(name, v != nullptr ? std::optional<std::string>(v) : std::nullopt);
    ::unsetenv(name);
  }
  ::setenv("STATE_DIRECTORY", "/var/lib/afsd-feeder:/var/lib/other", 1);
  EXPECT_EQ(state_dir(none), fs::path("/var/lib/afsd-feeder"));
  ::unsetenv("STATE_DIRECTORY");
  ::setenv("XDG_STATE_HOME", "/home/u/.state", 1);
  EXPECT_EQ(state_dir(none), fs::path("/home/u/.state/afsd-feeder"));
  ::unsetenv("XDG_STATE_HOME");
  ::setenv("HOME", "/home/u", 1);
  EXPECT_EQ(state_dir(none), fs::path("/home/u/.local/state/afsd-feeder"));
  ::unsetenv("HOME");
  EXPECT_THROW(state_dir(none), std::runtime_error);
  for (const auto& [name, value] : saved) {
    if (value) ::setenv(name.c_str(), value->c_str(), 1);
  }
}

}  // namespace
}  // namespace afsd::config
