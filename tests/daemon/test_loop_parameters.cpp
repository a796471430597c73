// make_loop_parameters: every key of the config's jam: section reaches the jam supervisor's own
// parameters (and the stopped speed the control limits share), value for value.
#include <gtest/gtest.h>

#include "daemon/loop_parameters.hpp"
#include "tests/support/config_files.hpp"

namespace afsd::daemon {
namespace {

using LoopParametersFromConfig = test::ConfigFiles;

TEST_F(LoopParametersFromConfig, JamSectionFillsTheSupervisorsParameters) {
  // Values unlike the defaults and unlike each other, so a key mapped to the wrong field shows.
  set("jam.torque_limit_percent", 71.0);
  set("jam.torque_hold_ms", 120.0);
  set("jam.torque_slope_percent_s", 650.0);
  set("jam.slope_window_ms", 40.0);
  set("jam.stopped_omega_rpm", 0.4);
  set("jam.stop_timeout_ms", 1500.0);
  set("jam.reverse_rpm", 25.0);
  set("jam.reverse_angle_deg", 270.0);
  set("jam.forward_rpm", 35.0);
  set("jam.forward_angle_deg", 300.0);
  set("jam.resume_factor", 0.6);
  set("jam.clean_interval_s", 12.0);
  set("jam.max_tries", 5);

  const LoopParameters p = make_loop_parameters(config::load_feeder_config(config()), 1);
  EXPECT_EQ(p.jam.torque_limit_percent, 71.0);
  EXPECT_EQ(p.jam.torque_hold_ms, 120.0);
  EXPECT_EQ(p.jam.torque_slope_percent_s, 650.0);
  EXPECT_EQ(p.jam.slope_window_ms, 40.0);
  EXPECT_EQ(p.jam.stopped_omega_rpm, 0.4);
  EXPECT_EQ(p.jam.stop_timeout_ms, 1500.0);
  EXPECT_EQ(p.jam.reverse_rpm, 25.0);
  EXPECT_EQ(p.jam.reverse_angle_deg, 270.0);
  EXPECT_EQ(p.jam.forward_rpm, 35.0);
  EXPECT_EQ(p.jam.forward_angle_deg, 300.0);
  EXPECT_EQ(p.jam.resume_factor, 0.6);
  EXPECT_EQ(p.jam.clean_interval_s, 12.0);
  EXPECT_EQ(p.jam.max_tries, 5);
  EXPECT_EQ(p.limits.stopped_omega_rpm, 0.4);
}

}  // namespace
}  // namespace afsd::daemon
