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
  replace("torque_limit_percent: 80.0", "torque_limit_percent: 71.0");
  replace("torque_hold_ms: 100.0", "torque_hold_ms: 120.0");
  replace("torque_slope_percent_s: 800.0", "torque_slope_percent_s: 650.0");
  replace("slope_window_ms: 50.0", "slope_window_ms: 40.0");
  replace("stopped_omega_rpm: 0.5", "stopped_omega_rpm: 0.4");
  replace("stop_timeout_ms: 2000.0", "stop_timeout_ms: 1500.0");
  replace("reverse_rpm: 30.0", "reverse_rpm: 25.0");
  replace("reverse_angle_deg: 360.0", "reverse_angle_deg: 270.0");
  replace("forward_rpm: 30.0", "forward_rpm: 35.0");
  replace("forward_angle_deg: 360.0", "forward_angle_deg: 300.0");
  replace("resume_factor: 0.7", "resume_factor: 0.6");
  replace("clean_interval_s: 10.0", "clean_interval_s: 12.0");
  replace("max_tries: 3", "max_tries: 5");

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
