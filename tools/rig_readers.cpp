#include "tools/rig_readers.hpp"

#include "idl/alarmPubSubTypes.h"
#include "idl/commandPubSubTypes.h"
#include "idl/demPubSubTypes.h"
#include "idl/drivePubSubTypes.h"
#include "idl/feederPubSubTypes.h"
#include "idl/healthPubSubTypes.h"

namespace afsd::tools {

RigReaders::RigReaders(long domain_id, const std::string& profile_file, const std::string& participant_name,
                       dds::Naming naming, const RigCallbacks& callbacks,
                       const std::function<void(const std::string&)>& left_out)
    : participant_(std::make_unique<dds::Participant>(domain_id, profile_file, participant_name, naming)) {
  using dds::TopicQos;
  subscribe<msg::DriveStatePubSubType>(dds::kDriveStateTopic, TopicQos::kTelemetry, callbacks.drive_state, left_out);
  subscribe<msg::DriveIdentityPubSubType>(dds::kDriveIdentityTopic, TopicQos::kState, callbacks.drive_identity,
                                          left_out);
  subscribe<msg::FeederSetpointPubSubType>(dds::kSetpointTopic, TopicQos::kTelemetry, callbacks.setpoint, left_out);
  subscribe<msg::FeederPredictionPubSubType>(dds::kPredictionTopic, TopicQos::kTelemetry, callbacks.prediction,
                                             left_out);
  subscribe<msg::DemResultPubSubType>(dds::kDemResultTopic, TopicQos::kState, callbacks.dem_result, left_out);
  subscribe<msg::AlarmPubSubType>(dds::kAlarmTopic, TopicQos::kAlarm, callbacks.alarm, left_out);
  subscribe<msg::LoopHealthPubSubType>(dds::kLoopHealthTopic, TopicQos::kState, callbacks.loop_health, left_out);
  subscribe<msg::FeederConfigurationPubSubType>(dds::kConfigurationTopic, TopicQos::kState, callbacks.configuration,
                                                left_out);
  subscribe<msg::FeederCommandPubSubType>(dds::kCommandTopic, TopicQos::kCommand, callbacks.command, left_out);
  subscribe<msg::CommandReplyPubSubType>(dds::kCommandReplyTopic, TopicQos::kReply, callbacks.command_reply, left_out);
}

template <typename PubSubType, typename Msg>
void RigReaders::subscribe(const char* topic, dds::TopicQos qos, const std::function<void(const Msg&)>& callback,
                           const std::function<void(const std::string&)>& left_out) {
  if (!callback) return;
  auto listener = std::make_unique<Listener<Msg>>(callback);
  try {
    participant_->make_reader<PubSubType>(topic, qos, listener.get());
  } catch (const std::exception& e) {
    left_out(std::string(e.what()) + " (not permitted?); left out");
    return;
  }
  listeners_.push_back(std::move(listener));
  ++readers_;
}

}  // namespace afsd::tools
