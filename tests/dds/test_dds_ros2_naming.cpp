// dds.ros2_naming: true puts the daemon's topics and types under the names a ROS 2 node on Fast DDS
// (rmw_fastrtps) looks for. The reader here is a plain Fast DDS participant with the default QoS
// and types that fastddsgen -typeros2 generated from idl/ (tests/dds/CMakeLists.txt; they are not
// linked with the project's own, afsd_idl), on topic rt/afsd/setpoint: a ROS 2 subscription to
// /afsd/setpoint with the sensor-data QoS (best effort, as the daemon publishes telemetry). It
// receives the daemon's setpoints, and afsd-cmd, following the config, still steers the daemon.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <string>

#include "feederPubSubTypes.h"
#include "tests/support/daemon_fixture.hpp"

namespace {

using namespace afsd::test;
namespace fdds = eprosima::fastdds::dds;

TEST_F(Daemon, Ros2NamingPublishesTheSetpointUnderTheRos2TopicAndTypeNames) {
  set("dds.ros2_naming", true);
  start();
  ok({"enable"});

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant = factory->create_participant(domain_, fdds::PARTICIPANT_QOS_DEFAULT);
  ASSERT_NE(participant, nullptr);
  fdds::TypeSupport type(new afsd::msg::FeederSetpointPubSubType());
  EXPECT_EQ(type.get_type_name(), "afsd::msg::dds_::FeederSetpoint_");  // what the ROS 2 package afsd names
  ASSERT_EQ(type.register_type(participant), ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic = participant->create_topic("rt/afsd/setpoint", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  fdds::DataReader* reader = subscriber->create_datareader(topic, qos);
  ASSERT_NE(reader, nullptr);

  afsd::msg::FeederSetpoint sample;
  bool enabled_seen = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!enabled_seen && std::chrono::steady_clock::now() < until) {
    if (!reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0.5))) continue;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      EXPECT_EQ(sample.gap_mm(), 3.0);  // rig.gap_mm of the shipped config
      EXPECT_GT(sample.cycle(), 0u);
      if (sample.enabled()) enabled_seen = true;
    }
  }
  EXPECT_TRUE(enabled_seen) << "no setpoint with enabled = true on rt/afsd/setpoint";
  participant->delete_contained_entities();
  factory->delete_participant(participant);
}

}  // namespace
