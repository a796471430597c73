// The CAN, CANopen, drive-profile and simulation keys: shipped values load, the keys are optional
// (older files keep loading with the documented defaults), and bad values are refused naming file,
// line, key and the allowed range.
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

using CanConfigFiles = test::ConfigFiles;

TEST_F(CanConfigFiles, ShippedValuesLoad) {
  set("canopen.sdo_timeout_ms", 150);
  set("simulation.overload_time_ms", 750);
  const FeederConfig c = load_feeder_config(config());
  EXPECT_EQ(c.canopen.sdo_timeout_ms, 150);
  EXPECT_EQ(c.canopen.sync_period_us, 2000);
  EXPECT_EQ(c.canopen.boot_timeout_ms, 2000);
  EXPECT_EQ(c.canopen.heartbeat_consumer_timeout_ms, 250);
  EXPECT_EQ(c.can.recovery_check_interval_ms, 100);
  EXPECT_DOUBLE_EQ(c.screw_drive.velocity_unit_rpm, 0.1);
  EXPECT_DOUBLE_EQ(c.traverse_drive.torque_unit_percent, 0.1);
  EXPECT_EQ(c.simulation.overload_time_ms, 750);
  EXPECT_DOUBLE_EQ(c.simulation.jam_clear_reverse_angle_deg, 180.0);
}

TEST_F(CanConfigFiles, KeysAreOptionalWithDocumentedDefaults) {
  erase("canopen");
  erase("simulation");
  erase("can.recovery_check_interval_ms");
  erase("can.bus_off_restart_ms");
  for (const std::string drive : {"screw", "traverse"}) {
    for (const char* key : {"velocity_unit_rpm", "torque_unit_percent", "profile_acceleration_drive_units",
                            "profile_deceleration_drive_units"}) {
      erase("drives." + drive + "." + key);
    }
  }
  const FeederConfig c = load_feeder_config(config());
  const CanopenConfig canopen_defaults;
  const SimulationConfig sim_defaults;
  EXPECT_EQ(c.canopen.sdo_timeout_ms, canopen_defaults.sdo_timeout_ms);
  EXPECT_EQ(c.canopen.sdo_retries, 2);
  EXPECT_EQ(c.canopen.boot_timeout_ms, 2000);
  EXPECT_EQ(c.canopen.heartbeat_producer_period_ms, 100);
  EXPECT_EQ(c.canopen.master_node_id, canopen_defaults.master_node_id);
  EXPECT_EQ(c.canopen.master_heartbeat_period_ms, 100);
  EXPECT_EQ(c.canopen.screw_consumer_timeout_ms, 300);
  EXPECT_EQ(c.canopen.traverse_consumer_timeout_ms, 400);
  EXPECT_DOUBLE_EQ(c.screw_drive.velocity_unit_rpm, 0.1);
  EXPECT_EQ(c.traverse_drive.profile_acceleration_drive_units, 200);
  EXPECT_DOUBLE_EQ(c.simulation.torque_limit_percent, sim_defaults.torque_limit_percent);
  EXPECT_EQ(c.canopen.screw_expected.vendor_id, 0x1DD);
  EXPECT_EQ(c.canopen.traverse_expected.product_code, canopen_defaults.traverse_expected.product_code);
  EXPECT_FALSE(c.canopen.traverse_expected.serial_number.has_value());
  EXPECT_EQ(c.simulation.screw_serial_number, 1);
  EXPECT_EQ(c.can.bus_off_restart_ms, 0) << "the daemon restarts no interface unless asked";
}

TEST_F(CanConfigFiles, BusOffRestartIsMillisecondsUpToAMinute) {
  set("can.bus_off_restart_ms", 500);
  EXPECT_EQ(load_feeder_config(config()).can.bus_off_restart_ms, 500);
  set("can.bus_off_restart_ms", -1);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "can.bus_off_restart_ms");
  EXPECT_NE(std::string(e.what()).find("allowed 0 <= value <= 60000"), std::string::npos) << e.what();
}

TEST_F(CanConfigFiles, SdoTimeoutOutOfRangeNamesKeyLineAndRange) {
  set("canopen.sdo_timeout_ms", 0);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.file(), config().string());
  EXPECT_EQ(e.key(), "canopen.sdo_timeout_ms");
  EXPECT_EQ(e.line(), line_of("canopen.sdo_timeout_ms"));
  EXPECT_NE(std::string(e.what()).find("allowed 1 <= value <= 60000"), std::string::npos) << e.what();
}

TEST_F(CanConfigFiles, RetriesMustBeIntegers) {
  set("canopen.sdo_retries", "two");
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "canopen.sdo_retries");
  EXPECT_NE(std::string(e.what()).find("is not an integer"), std::string::npos) << e.what();
}

TEST_F(CanConfigFiles, HeartbeatTimeoutMustExceedItsPeriod) {
  set("canopen.heartbeat_consumer_timeout_ms", 100);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "canopen.heartbeat_consumer_timeout_ms");
  EXPECT_EQ(e.line(), line_of("canopen.heartbeat_consumer_timeout_ms"));
  EXPECT_NE(std::string(e.what()).find("must exceed heartbeat_producer_period_ms"), std::string::npos) << e.what();
}

TEST_F(CanConfigFiles, MasterNodeIdMustNotBeADrives) {
  set("canopen.master_node_id", 2);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "canopen.master_node_id");
  EXPECT_EQ(e.line(), line_of("canopen.master_node_id"));
  EXPECT_NE(std::string(e.what()).find("2 is already drives.traverse.node_id; the master needs a node ID of its own"),
            std::string::npos)
      << e.what();
}

TEST_F(CanConfigFiles, ConsumerTimeoutAtLeastTwiceTheMastersPeriod) {
  set("canopen.screw_consumer_timeout_ms", 199);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "canopen.screw_consumer_timeout_ms");
  EXPECT_NE(std::string(e.what()).find("199 ms must be at least twice master_heartbeat_period_ms 100 ms"),
            std::string::npos)
      << e.what();
}

TEST_F(CanConfigFiles, TraverseConsumerTimeoutNotBelowTheScrews) {
  set("canopen.traverse_consumer_timeout_ms", 250);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "canopen.traverse_consumer_timeout_ms");
  EXPECT_NE(std::string(e.what()).find("must not be below screw_consumer_timeout_ms 300 ms"), std::string::npos)
      << e.what();
}

TEST_F(CanConfigFiles, NoMasterHeartbeatLeavesTheConsumerTimesUnchecked) {
  set("canopen.master_heartbeat_period_ms", 0);
  set("canopen.screw_consumer_timeout_ms", 1);
  EXPECT_EQ(load_feeder_config(config()).canopen.master_heartbeat_period_ms, 0);
}

TEST_F(CanConfigFiles, SyncPeriodNotShorterThanTheLoop) {
  set("canopen.sync_period_us", 1000);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "canopen.sync_period_us");
  EXPECT_NE(std::string(e.what()).find("shorter than one loop period"), std::string::npos) << e.what();
}

TEST_F(CanConfigFiles, DriveProfileValuesAreRangeChecked) {
  set("drives.screw.velocity_unit_rpm", -0.1);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "drives.screw.velocity_unit_rpm");
  EXPECT_NE(std::string(e.what()).find("0 < value <= 100 rpm"), std::string::npos) << e.what();
}

TEST_F(CanConfigFiles, UnknownCanopenKeyIsRefused) {
  set("canopen.sdo_retry", 3);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "canopen.sdo_retry");
  EXPECT_EQ(e.line(), line_of("canopen.sdo_retry"));
}

TEST_F(CanConfigFiles, OverloadAboveTorqueLimitCouldNeverTrip) {
  set("simulation.overload_torque_percent", 350.0);
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "simulation.overload_torque_percent");
  EXPECT_NE(std::string(e.what()).find("exceeds torque_limit_percent"), std::string::npos) << e.what();
}

// The identity keys take hex as a drive's manual writes it; a serial is checked only when given.
TEST_F(CanConfigFiles, ExpectedIdentityInHexWithOptionalSerials) {
  FeederConfig c = load_feeder_config(config());
  EXPECT_EQ(c.canopen.screw_expected.vendor_id, 0x1DD);
  EXPECT_EQ(c.canopen.traverse_expected.product_code, 0x000A2000);
  EXPECT_FALSE(c.canopen.screw_expected.serial_number.has_value());
  EXPECT_EQ(c.simulation.traverse_serial_number, 2);
  set("canopen.screw_expected_serial_number", YAML::Load("0xFFFFFFFF"));
  set("canopen.traverse_expected_product_code", 4096);
  c = load_feeder_config(config());
  EXPECT_EQ(c.canopen.screw_expected.serial_number, 0xFFFFFFFFL);
  EXPECT_FALSE(c.canopen.traverse_expected.serial_number.has_value());
  EXPECT_EQ(c.canopen.traverse_expected.product_code, 4096);
}

TEST_F(CanConfigFiles, ExpectedIdentityOutsideThirtyTwoBitsIsRefused) {
  set("canopen.screw_expected_vendor_id", YAML::Load("0x100000000"));
  const ConfigError e = expect_error();
  EXPECT_EQ(e.key(), "canopen.screw_expected_vendor_id");
  EXPECT_NE(std::string(e.what()).find("allowed 0 <= value <= 4294967295"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace afsd::config
