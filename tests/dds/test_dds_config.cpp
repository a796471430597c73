// The dds section of the config: shipped values, the optional profile resolved beside the config,
// and each kind of bad value refused with its key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/feeder_config.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tests/support/config_files.hpp"

namespace afsd::config {
namespace {

namespace fs = std::filesystem;

class DdsConfigFiles : public test::ConfigFiles {
 protected:
  // The key the error names, or "" when the config loaded.
  std::string error_key() {
    try {
      load_feeder_config(config());
    } catch (const ConfigError& e) {
      return e.key();
    }
    return "";
  }
};

TEST_F(DdsConfigFiles, ShippedValues) {
  const FeederConfig c = load_feeder_config(config());
  EXPECT_EQ(c.dds.domain_id, 0);
  EXPECT_EQ(fs::path(c.dds.profile_file), dir_ / "fastdds-profile.xml");
  EXPECT_TRUE(fs::is_regular_file(c.dds.profile_file));
  EXPECT_DOUBLE_EQ(c.dds.telemetry_rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(c.dds.health_rate_hz, 2.0);
  EXPECT_TRUE(c.dds.clean_shm_on_start);
  EXPECT_FALSE(c.dds.ros2_naming);
}

TEST_F(DdsConfigFiles, Ros2NamingIsOptionalAndBoolean) {
  set("dds.ros2_naming", true);
  EXPECT_TRUE(load_feeder_config(config()).dds.ros2_naming);
  erase("dds.ros2_naming");
  EXPECT_FALSE(load_feeder_config(config()).dds.ros2_naming);  // a config from before the key
  set("dds.ros2_naming", "ros");
  EXPECT_EQ(error_key(), "dds.ros2_naming");
}

TEST_F(DdsConfigFiles, ProfileIsOptionalAndAbsolutePathsStay) {
  set("dds.profile_file", "/etc/afsd/secure.xml");
  EXPECT_EQ(load_feeder_config(config()).dds.profile_file, "/etc/afsd/secure.xml");
  erase("dds.profile_file");
  EXPECT_EQ(load_feeder_config(config()).dds.profile_file, "");
}

TEST_F(DdsConfigFiles, DomainIdOutOfRange) {
  set("dds.domain_id", 233);
  EXPECT_EQ(error_key(), "dds.domain_id");
}

TEST_F(DdsConfigFiles, TelemetryFasterThanTheLoopIsRefused) {
  set("dds.telemetry_rate_hz", 600.0);
  EXPECT_EQ(error_key(), "dds.telemetry_rate_hz");
}

TEST_F(DdsConfigFiles, ZeroHealthRateIsRefused) {
  set("dds.health_rate_hz", 0);
  EXPECT_EQ(error_key(), "dds.health_rate_hz");
}

TEST_F(DdsConfigFiles, NonBooleanCleanFlagIsRefused) {
  set("dds.clean_shm_on_start", "sometimes");
  EXPECT_EQ(error_key(), "dds.clean_shm_on_start");
}

TEST_F(DdsConfigFiles, UnknownKeyIsRefused) {
  set("dds.telemetry_rate", 10);
  EXPECT_EQ(error_key(), "dds.telemetry_rate");
}

TEST_F(DdsConfigFiles, MissingSectionIsRefused) {
  erase("dds");
  set("unused_dds.domain_id", 0);
  // A section under another name is unknown at the top level; the missing one is reported first.
  EXPECT_EQ(error_key(), "dds");
}

}  // namespace
}  // namespace afsd::config
