// The DDS bridge against real Fast DDS participants in this process: every topic carries its
// sample's content, QoS is what docs/architecture.md section 7 asks, a late joiner gets the transient-local
// state, commands go round trip with their reply, and telemetry is decimated newest-first.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "daemon/dds/dds_bridge.hpp"
#include "dds_test_support.hpp"
#include "idl/alarmPubSubTypes.h"
#include "idl/commandPubSubTypes.h"
#include "idl/demPubSubTypes.h"
#include "idl/drivePubSubTypes.h"
#include "idl/feederPubSubTypes.h"
#include "idl/healthPubSubTypes.h"

namespace afsd::dds {
namespace {

using test::Collector;
using test::eventually;
namespace fdds = eprosima::fastdds::dds;

// Domain IDs private to this file's tests (ctest may run them in parallel).
config::DdsConfig test_config(long domain_id, double telemetry_rate_hz = 50.0) {
  config::DdsConfig c;
  c.domain_id = domain_id;
  c.telemetry_rate_hz = telemetry_rate_hz;
  c.health_rate_hz = 20.0;
  // Not in tests: ctest runs them in parallel, and a cleaner can catch another process's segment
  // between its creation and its lock. The cleaner has its own tests on a private directory.
  c.clean_shm_on_start = false;
  return c;
}

SetpointSample setpoint(std::uint64_t cycle) {
  SetpointSample s;
  s.cycle = cycle;
  s.enabled = true;
  s.target_mode = TargetMode::kOmega;
  s.omega_asked_rpm = 100.0;
  s.omega_cmd_rpm = 64.0;
  s.omega_measured_rpm = 63.5;
  s.u_asked_mm_s = 20.0;
  s.u_cmd_mm_s = 5.0;
  s.u_measured_mm_s = 5.1;
  s.gap_mm = 3.0;
  s.clamp_reason = ClampReason::kJamMargin;
  return s;
}

LoopHealthSample health() {
  LoopHealthSample h;
  h.period_us = 2000.0;
  h.wake_latency_p99_us = 42.0;
  h.wake_latency_max_us = 80.0;
  h.overruns = 3;
  h.cycles = 123456;
  h.bus_state = BusState::kSimulated;
  h.sched_policy.set("SCHED_FIFO");
  h.sched_priority = 80;
  return h;
}

TEST(DdsBridge, EveryTopicCarriesItsSample) {
  DdsBridge bridge(test_config(171));
  Participant peer(171, "", "test-peer");
  Collector<msg::DriveState> drives;
  Collector<msg::FeederSetpoint> setpoints;
  Collector<msg::FeederPrediction> predictions;
  Collector<msg::DemResult> dems;
  Collector<msg::Alarm> alarms;
  Collector<msg::LoopHealth> healths;
  Collector<msg::FeederConfiguration> configurations;
  std::vector<fdds::DataReader*> readers{
      peer.make_reader<msg::DriveStatePubSubType>(kDriveStateTopic, TopicQos::kTelemetry, &drives),
      peer.make_reader<msg::FeederSetpointPubSubType>(kSetpointTopic, TopicQos::kTelemetry, &setpoints),
      peer.make_reader<msg::FeederPredictionPubSubType>(kPredictionTopic, TopicQos::kTelemetry, &predictions),
      peer.make_reader<msg::DemResultPubSubType>(kDemResultTopic, TopicQos::kState, &dems),
      peer.make_reader<msg::AlarmPubSubType>(kAlarmTopic, TopicQos::kAlarm, &alarms),
      peer.make_reader<msg::LoopHealthPubSubType>(kLoopHealthTopic, TopicQos::kState, &healths),
      peer.make_reader<msg::FeederConfigurationPubSubType>(kConfigurationTopic, TopicQos::kState, &configurations)};
  for (auto* r : readers) ASSERT_TRUE(test::reader_matched(r)) << r->get_topicdescription()->get_name();

  DriveStateSample screw;
  screw.node_id = 1;
  screw.role = DriveRole::kScrew;
  screw.cia402_state = Cia402State::kOperationEnabled;
  screw.statusword = 0x0627;
  screw.velocity_rpm = 63.5;
  screw.torque_percent = 35.5;
  screw.error_code = 0x3231;
  screw.alarm_name.set("AL023");
  screw.heartbeat_ok = true;
  PredictionSample prediction;
  prediction.powder_name.set("B");
  prediction.rf = 12.0;
  prediction.rf_crit = 15.1;
  prediction.omega_jam_rpm = 80.0;
  prediction.margin = 1.0 - 12.0 / 15.1;
  prediction.mfr_g_s = 0.42;
  prediction.model_version = 3;
  prediction.deposited_g_per_mm = 0.021;
  AlarmSample alarm;
  alarm.alarm_id = 9;
  alarm.severity = AlarmSeverity::kError;
  alarm.code = 101;
  alarm.source.set("command");
  alarm.field.set("omega_target_rpm");
  alarm.message.set("500 rpm is above omega_max_rpm 120 rpm");
  DemResultSample dem;
  dem.case_id = 4;
  dem.phi_cell1_mean = 0.61;
  dem.jammed = true;
  dem.particles = 20000;
  ConfigurationSample configuration;
  configuration.powder_name.set("B");
  configuration.gap_mm = 3.0;
  configuration.loop_rate_hz = 500.0;

  ASSERT_TRUE(bridge.push_alarm(alarm));
  ASSERT_TRUE(bridge.push_dem_result(dem));
  bridge.publish_configuration(configuration);
  // Best-effort telemetry may be lost on the wire; the loop sends it every cycle, so do the same.
  const bool all_arrived = eventually([&] {
    bridge.push_drive_state(screw);
    bridge.push_setpoint(setpoint(1));
    bridge.push_prediction(prediction);
    bridge.push_health(health());
    return drives.count() > 0 && setpoints.count() > 0 && predictions.count() > 0 && healths.count() > 0 &&
           alarms.count() > 0 && dems.count() > 0 && configurations.count() > 0;
  });
  ASSERT_TRUE(all_arrived);

  const msg::DriveState d = drives.samples().front();
  EXPECT_EQ(d.node_id(), 1);
  EXPECT_EQ(d.role(), msg::DRIVE_SCREW);
  EXPECT_EQ(d.cia402_state(), msg::CIA402_OPERATION_ENABLED);
  EXPECT_EQ(d.statusword(), 0x0627);
  EXPECT_DOUBLE_EQ(d.torque_percent(), 35.5);
  EXPECT_EQ(d.error_code(), 0x3231);
  EXPECT_EQ(d.alarm_name().to_string(), "AL023");
  EXPECT_TRUE(d.heartbeat_ok());
  EXPECT_GT(d.time_unix_ns(), 0U) << "the bridge stamps unstamped samples";

  const msg::FeederSetpoint s = setpoints.samples().front();
  EXPECT_DOUBLE_EQ(s.omega_asked_rpm(), 100.0);
  EXPECT_DOUBLE_EQ(s.omega_cmd_rpm(), 64.0);
  EXPECT_DOUBLE_EQ(s.u_cmd_mm_s(), 5.0);
  EXPECT_EQ(s.clamp_reason(), msg::CLAMP_JAM_MARGIN);
  EXPECT_EQ(s.target_mode(), msg::TARGET_OMEGA);

  const msg::FeederPrediction p = predictions.samples().front();
  EXPECT_EQ(p.powder_name().to_string(), "B");
  EXPECT_DOUBLE_EQ(p.rf(), 12.0);
  EXPECT_DOUBLE_EQ(p.rf_crit(), 15.1);
  EXPECT_DOUBLE_EQ(p.margin(), 1.0 - 12.0 / 15.1);
  EXPECT_EQ(p.model_version(), 3U);
  EXPECT_DOUBLE_EQ(p.deposited_g_per_mm(), 0.021);

  const msg::LoopHealth h = healths.samples().front();
  EXPECT_DOUBLE_EQ(h.wake_latency_p99_us(), 42.0);
  EXPECT_EQ(h.overruns(), 3U);
  EXPECT_EQ(h.bus_state(), msg::BUS_SIMULATED);
  EXPECT_EQ(h.sched_policy().to_string(), "SCHED_FIFO");

  const msg::Alarm a = alarms.samples().front();
  EXPECT_EQ(a.alarm_id(), 9U);
  EXPECT_EQ(a.severity(), msg::SEVERITY_ERROR);
  EXPECT_EQ(a.field().to_string(), "omega_target_rpm");
  EXPECT_EQ(a.message().to_string(), "500 rpm is above omega_max_rpm 120 rpm");

  const msg::DemResult r = dems.samples().front();
  EXPECT_EQ(r.case_id(), 4U);
  EXPECT_TRUE(r.jammed());
  EXPECT_EQ(r.particles(), 20000U);

  const msg::FeederConfiguration c = configurations.samples().front();
  EXPECT_EQ(c.powder_name().to_string(), "B");
  EXPECT_DOUBLE_EQ(c.loop_rate_hz(), 500.0);
}

TEST(DdsBridge, TelemetryIsBestEffortWhileAlarmsAndRepliesAreReliable) {
  DdsBridge bridge(test_config(172));
  Participant peer(172, "", "test-peer");
  // A reader that insists on reliability cannot match a best-effort writer: Fast DDS reports the
  // incompatibility, which proves the writer's QoS. Reliable readers on alarm and reply do match.
  fdds::DataReaderQos reliable = reader_qos(TopicQos::kTelemetry);
  reliable.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  fdds::DataReader* probe = peer.make_reader<msg::FeederSetpointPubSubType>(kSetpointTopic, TopicQos::kTelemetry);
  fdds::Subscriber* subscriber = peer.get()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  ASSERT_NE(subscriber, nullptr);
  fdds::DataReader* strict =
      subscriber->create_datareader(peer.get()->lookup_topicdescription(kSetpointTopic), reliable);
  ASSERT_NE(strict, nullptr);
  fdds::DataReader* alarm_reader = peer.make_reader<msg::AlarmPubSubType>(kAlarmTopic, TopicQos::kAlarm);
  fdds::DataReader* reply_reader = peer.make_reader<msg::CommandReplyPubSubType>(kCommandReplyTopic, TopicQos::kReply);

  ASSERT_TRUE(test::reader_matched(probe));
  ASSERT_TRUE(test::reader_matched(alarm_reader));
  ASSERT_TRUE(test::reader_matched(reply_reader));
  ASSERT_TRUE(eventually([&] {
    fdds::RequestedIncompatibleQosStatus status;
    strict->get_requested_incompatible_qos_status(status);
    return status.total_count > 0;
  }));
  fdds::SubscriptionMatchedStatus strict_status;
  strict->get_subscription_matched_status(strict_status);
  EXPECT_EQ(strict_status.current_count, 0);
  EXPECT_EQ(reader_qos(TopicQos::kAlarm).reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(writer_qos(TopicQos::kTelemetry).history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(writer_qos(TopicQos::kState).durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
}

TEST(DdsBridge, LateJoinerGetsHealthConfigurationAndRecentAlarms) {
  DdsBridge bridge(test_config(173));
  ConfigurationSample configuration;
  configuration.powder_name.set("C");
  bridge.publish_configuration(configuration);
  ASSERT_TRUE(bridge.push_health(health()));
  AlarmSample alarm;
  alarm.alarm_id = 1;
  alarm.message.set("heartbeat lost: traverse");
  ASSERT_TRUE(bridge.push_alarm(alarm));
  // Wait until the bridge has written all three into its (transient-local) histories, with nobody
  // subscribed; only then does the monitor join.
  ASSERT_TRUE(eventually([&] { return bridge.counters().published_samples >= 3; }));

  Participant late(173, "", "late-monitor");
  Collector<msg::LoopHealth> healths;
  Collector<msg::FeederConfiguration> configurations;
  Collector<msg::Alarm> alarms;
  late.make_reader<msg::LoopHealthPubSubType>(kLoopHealthTopic, TopicQos::kState, &healths);
  late.make_reader<msg::FeederConfigurationPubSubType>(kConfigurationTopic, TopicQos::kState, &configurations);
  late.make_reader<msg::AlarmPubSubType>(kAlarmTopic, TopicQos::kAlarm, &alarms);
  ASSERT_TRUE(eventually([&] { return healths.count() > 0 && configurations.count() > 0 && alarms.count() > 0; }));
  EXPECT_EQ(healths.samples().front().cycles(), 123456U);
  EXPECT_EQ(configurations.samples().front().powder_name().to_string(), "C");
  EXPECT_EQ(alarms.samples().front().message().to_string(), "heartbeat lost: traverse");
}

TEST(DdsBridge, CommandRoundTripWithReply) {
  DdsBridge bridge(test_config(174));
  Participant operator_side(174, "", "test-operator");
  Collector<msg::CommandReply> replies;
  fdds::DataWriter* writer = operator_side.make_writer<msg::FeederCommandPubSubType>(kCommandTopic, TopicQos::kCommand);
  fdds::DataReader* reader =
      operator_side.make_reader<msg::CommandReplyPubSubType>(kCommandReplyTopic, TopicQos::kReply, &replies);
  ASSERT_TRUE(test::writer_matched(writer));
  ASSERT_TRUE(test::reader_matched(reader));

  msg::FeederCommand command;
  command.command_id(77);
  command.sender("test-operator");
  command.kind(msg::COMMAND_SET);
  command.target_mode(msg::TARGET_MFR);
  command.mfr_target_g_s(0.5);
  command.u_target_given(true);
  command.u_target_mm_s(20.0);
  ASSERT_TRUE(writer->write(&command));

  CommandSample received;
  ASSERT_TRUE(eventually([&] { return bridge.pop_command(received); }));
  EXPECT_EQ(received.command_id, 77U);
  EXPECT_EQ(received.sender.view(), "test-operator");
  EXPECT_EQ(received.kind, CommandKind::kSet);
  EXPECT_EQ(received.target_mode, TargetMode::kMfr);
  EXPECT_DOUBLE_EQ(received.mfr_target_g_s, 0.5);
  EXPECT_TRUE(received.u_target_given);
  EXPECT_DOUBLE_EQ(received.u_target_mm_s, 20.0);
  EXPECT_TRUE(is_known(received.kind));
  EXPECT_EQ(bridge.counters().commands_received, 1U);

  ASSERT_TRUE(bridge.push_reply(make_reply(received, false, "mfr_target_g_s", "above the jam limit at U = 20 mm/s")));
  ASSERT_TRUE(eventually([&] { return replies.count() > 0; }));
  const msg::CommandReply reply = replies.samples().front();
  EXPECT_EQ(reply.command_id(), 77U);
  EXPECT_EQ(reply.sender().to_string(), "test-operator");
  EXPECT_FALSE(reply.accepted());
  EXPECT_EQ(reply.field().to_string(), "mfr_target_g_s");
  EXPECT_EQ(reply.reason().to_string(), "above the jam limit at U = 20 mm/s");
}

TEST(DdsBridge, UnknownCommandKindArrivesMarkedUnknown) {
  DdsBridge bridge(test_config(175));
  Participant operator_side(175, "", "test-operator");
  fdds::DataWriter* writer = operator_side.make_writer<msg::FeederCommandPubSubType>(kCommandTopic, TopicQos::kCommand);
  ASSERT_TRUE(test::writer_matched(writer));
  msg::FeederCommand command;
  command.command_id(5);
  command.kind(static_cast<msg::CommandKind>(40));  // from a newer peer
  ASSERT_TRUE(writer->write(&command));
  CommandSample received;
  ASSERT_TRUE(eventually([&] { return bridge.pop_command(received); }));
  EXPECT_FALSE(is_known(received.kind));
}

TEST(DdsBridge, TelemetryIsDecimatedAndTheNewestSampleWins) {
  // 5 Hz telemetry: 40 setpoints pushed back to back fall into one or two publishing periods.
  DdsBridge bridge(test_config(176, 5.0));
  Participant peer(176, "", "test-peer");
  Collector<msg::FeederSetpoint> setpoints;
  Collector<msg::DriveState> drives;
  ASSERT_TRUE(test::reader_matched(
      peer.make_reader<msg::FeederSetpointPubSubType>(kSetpointTopic, TopicQos::kTelemetry, &setpoints)));
  ASSERT_TRUE(test::reader_matched(
      peer.make_reader<msg::DriveStatePubSubType>(kDriveStateTopic, TopicQos::kTelemetry, &drives)));

  for (std::uint64_t cycle = 1; cycle <= 40; ++cycle) {
    ASSERT_TRUE(bridge.push_setpoint(setpoint(cycle)));
    for (std::uint16_t node : {1, 2}) {
      DriveStateSample d;
      d.node_id = node;
      d.velocity_rpm = static_cast<double>(cycle);
      ASSERT_TRUE(bridge.push_drive_state(d));
    }
  }
  ASSERT_TRUE(eventually([&] {
    const auto all = setpoints.samples();
    return !all.empty() && all.back().cycle() == 40;
  }));
  const auto received = setpoints.samples();
  EXPECT_LT(received.size(), 40U);
  for (std::size_t i = 1; i < received.size(); ++i) EXPECT_GT(received[i].cycle(), received[i - 1].cycle());

  // Both drives' newest sample arrives (keyed by node, newest per node).
  ASSERT_TRUE(eventually([&] {
    int newest = 0;
    for (const auto& d : drives.samples()) newest += d.velocity_rpm() == 40.0 ? 1 : 0;
    return newest == 2;
  }));
  EXPECT_EQ(bridge.counters().dropped_samples, 0U);
}

TEST(DdsBridge, StartRemovesStaleSharedMemoryFiles) {
  // A segment and its lock as a crashed participant leaves them (nobody holds the lock).
  // 16 characters of [0-9a-z], unique per test process: "afsdtest" and 8 digits of the pid.
  const std::string id = "afsdtest" + std::to_string(100000000 + ::getpid() % 100000000).substr(1);
  const std::filesystem::path segment = std::filesystem::path("/dev/shm") / ("fastrtps_" + id);
  const std::filesystem::path lock = segment.string() + "_el";
  std::ofstream(segment) << "x";
  std::ofstream(lock) << "x";
  config::DdsConfig c = test_config(178);
  c.clean_shm_on_start = true;
  DdsBridge bridge(c);
  EXPECT_FALSE(std::filesystem::exists(segment));
  EXPECT_FALSE(std::filesystem::exists(lock));
}

TEST(DdsBridge, LoadsTheShippedProfileAndRefusesABadOne) {
  config::DdsConfig c = test_config(177);
  c.profile_file = std::string(AFSD_SOURCE_DIR) + "/config/fastdds-profile.xml";
  EXPECT_NO_THROW(DdsBridge bridge(c));
  // A restart in the same process (config reload) loads the same file again.
  EXPECT_NO_THROW(DdsBridge bridge(c));
  c.profile_file = "/nonexistent/profile.xml";
  try {
    DdsBridge bridge(c);
    FAIL() << "a missing profile file must not start";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/profile.xml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace afsd::dds
