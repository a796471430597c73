// Topic names, their QoS (docs/architecture.md section 7) and participant creation, shared by the daemon's
// bridge and the tools (afsd-monitor, afsd-cmd) so that both ends always agree.
#pragma once

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <string>

namespace afsd::dds {

enum class TopicQos {
  kTelemetry,  // best-effort, volatile, keep-last: only the newest value matters
  kCommand,    // reliable, volatile: a command must arrive, but never replay to a late-joining daemon
  kReply,      // reliable, transient-local keep-last 32: the daemon may answer before it has matched
               // the sender's reader (discovery is not symmetric); the history still delivers it
  kAlarm,      // reliable, transient-local keep-last 32: a late monitor sees the recent alarms
  kState,      // reliable, transient-local keep-last 1: health, configuration, DEM result
  kPresence,   // kState plus automatic liveliness with a kPresenceLeaseS lease: a DEM worker's
               // announcement, whose liveliness tells the daemon the worker is still there
};

// A worker killed without goodbye is noticed this long after its last liveliness assertion.
inline constexpr double kPresenceLeaseS = 2.0;

inline constexpr const char* kDriveStateTopic = "afsd/drive_state";
inline constexpr const char* kDriveIdentityTopic = "afsd/drive_identity";  // kState QoS, keyed by node
inline constexpr const char* kSetpointTopic = "afsd/setpoint";
inline constexpr const char* kPredictionTopic = "afsd/prediction";
inline constexpr const char* kDemResultTopic = "afsd/dem_result";
inline constexpr const char* kDemRequestTopic = "afsd/dem_request";  // kReply QoS: a worker matched late still gets it
inline constexpr const char* kDemWorkerTopic = "afsd/dem_worker";    // kPresence QoS
inline constexpr const char* kAlarmTopic = "afsd/alarm";
inline constexpr const char* kLoopHealthTopic = "afsd/loop_health";
inline constexpr const char* kConfigurationTopic = "afsd/configuration";
inline constexpr const char* kCommandTopic = "afsd/command";
inline constexpr const char* kCommandReplyTopic = "afsd/command_reply";

// How topics and types are named on the wire (dds.ros2_naming). kAfsd: the names above and the
// fastddsgen type names ("afsd::msg::FeederSetpoint"). kRos2: what a ROS 2 node on Fast DDS reads,
// the topic "rt/" + name (ROS 2 topic /afsd/setpoint) and the type name fastddsgen -typeros2 gives
// ("afsd::msg::dds_::FeederSetpoint_", the ROS 2 package afsd's msg/FeederSetpoint). The data are
// the same (docs/dds-interop.md).
enum class Naming { kAfsd, kRos2 };
std::string wire_topic_name(const char* topic_name, Naming naming);
std::string wire_type_name(const std::string& type_name, Naming naming);

// The participant profile every afsd program looks up in its XML profile file.
inline constexpr const char* kParticipantProfile = "afsd_participant";

inline constexpr int kAlarmHistoryDepth = 32;
inline constexpr int kCommandHistoryDepth = 32;

eprosima::fastdds::dds::DataWriterQos writer_qos(TopicQos qos);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicQos qos);

// A fastddsgen type whose deserialize() does not throw. The generated one catches only
// NotEnoughMemoryException: a sample with another encapsulation (its first byte not zero), which
// any host on the domain can send, threw BadParamException out of take_next_sample() and ended the
// reading process (found by tests/fuzz/fuzz_command). Such a sample now does not deserialize, and
// Fast DDS drops it as it does a truncated one.
template <typename PubSubType>
class CheckedType : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSubType::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
};

// One DomainParticipant with a publisher and a subscriber, and the topics created on it. Not for the
// real-time thread: creation allocates and talks to the network.
class Participant {
 public:
  // Loads `profile_file` (if not empty) and takes the participant QoS from its "afsd_participant"
  // profile; the domain ID from the argument wins over the file. Its topics and types are named as
  // `naming` says. Throws std::runtime_error on failure.
  Participant(long domain_id, const std::string& profile_file, const std::string& participant_name,
              Naming naming = Naming::kAfsd);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // PubSubType is a fastddsgen-generated TopicDataType (e.g. afsd::msg::FeederSetpointPubSubType),
  // registered as its CheckedType; topic_name is one of the names above, whatever the naming.
  template <typename PubSubType>
  eprosima::fastdds::dds::DataWriter* make_writer(const char* topic_name, TopicQos qos,
                                                  eprosima::fastdds::dds::DataWriterListener* listener = nullptr) {
    return make_writer(topic(topic_name, eprosima::fastdds::dds::TypeSupport(new CheckedType<PubSubType>())), qos,
                       listener);
  }
  template <typename PubSubType>
  eprosima::fastdds::dds::DataReader* make_reader(const char* topic_name, TopicQos qos,
                                                  eprosima::fastdds::dds::DataReaderListener* listener = nullptr) {
    return make_reader(topic(topic_name, eprosima::fastdds::dds::TypeSupport(new CheckedType<PubSubType>())), qos,
                       listener);
  }

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }

 private:
  eprosima::fastdds::dds::Topic* topic(const char* name, const eprosima::fastdds::dds::TypeSupport& type);
  eprosima::fastdds::dds::DataWriter* make_writer(eprosima::fastdds::dds::Topic* topic, TopicQos qos,
                                                  eprosima::fastdds::dds::DataWriterListener* listener);
  eprosima::fastdds::dds::DataReader* make_reader(eprosima::fastdds::dds::Topic* topic, TopicQos qos,
                                                  eprosima::fastdds::dds::DataReaderListener* listener);

  Naming naming_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

// Current CLOCK_REALTIME in ns since the Unix epoch (the samples' time_unix_ns).
std::uint64_t now_unix_ns() noexcept;

}  // namespace afsd::dds
