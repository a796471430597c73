#include "dds/topics.hpp"

#include <ctime>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <stdexcept>

namespace afsd::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

struct QosParts {
  fdds::ReliabilityQosPolicyKind reliability;
  fdds::DurabilityQosPolicyKind durability;
  int depth;
  double lease_s = 0.0;  // > 0: automatic liveliness with this lease
};

QosParts parts(TopicQos qos) {
  switch (qos) {
    case TopicQos::kTelemetry: return {fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1};
    case TopicQos::kCommand:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, kCommandHistoryDepth};
    case TopicQos::kReply:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, kCommandHistoryDepth};
    case TopicQos::kAlarm:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, kAlarmHistoryDepth};
    case TopicQos::kState: return {fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1};
    case TopicQos::kPresence:
      return {fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1, kPresenceLeaseS};
  }
  throw std::logic_error("unknown TopicQos");
}

template <typename Qos>
void apply(Qos& q, const QosParts& p) {
  // Data sharing would leave /dev/shm segments without lock files after a crash (nothing can tell
  // them stale) and would bypass a UDP-only profile between processes on one host; at 50 Hz its
  // zero-copy gains nothing. The transports of the profile decide.
  q.data_sharing().off();
  q.reliability().kind = p.reliability;
  q.durability().kind = p.durability;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = p.depth;
  if (p.lease_s > 0.0) {
    q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(p.lease_s);
  }
}

}  // namespace

fdds::DataWriterQos writer_qos(TopicQos qos) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  apply(q, parts(qos));
  if (qos == TopicQos::kPresence) {
    // Asserted by the participant itself, several times per lease.
    q.liveliness().announcement_period = eprosima::fastrtps::Duration_t(kPresenceLeaseS / 4.0);
  }
  return q;
}

fdds::DataReaderQos reader_qos(TopicQos qos) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  QosParts p = parts(qos);
  // Telemetry readers keep a few samples so a listener that is briefly late loses none.
  if (qos == TopicQos::kTelemetry) p.depth = 8;
  apply(q, p);
  return q;
}

std::string wire_topic_name(const char* topic_name, Naming naming) {
  return naming == Naming::kRos2 ? std::string("rt/") + topic_name : std::string(topic_name);
}

std::string wire_type_name(const std::string& type_name, Naming naming) {
  if (naming != Naming::kRos2) return type_name;
  // fastddsgen -typeros2: "dds_" before the last scope, "_" after the name (and nothing else differs
  // in the generated code).
  const std::size_t last = type_name.rfind("::");
  const std::size_t name_begin = last == std::string::npos ? 0 : last + 2;
  return type_name.substr(0, name_begin) + "dds_::" + type_name.substr(name_begin) + "_";
}

Participant::Participant(long domain_id, const std::string& profile_file, const std::string& participant_name,
                         Naming naming)
    : naming_(naming) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  if (!profile_file.empty()) {
    if (factory->load_XML_profiles_file(profile_file) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS cannot load the XML profile file '" + profile_file + "'");
    }
    if (factory->get_participant_qos_from_profile(kParticipantProfile, qos) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("the XML profile file '" + profile_file + "' has no participant profile '" +
                               kParticipantProfile + "'");
    }
  }
  qos.name(participant_name);
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos);
  if (participant_ == nullptr) {
    throw std::runtime_error("Fast DDS cannot create a participant on domain " + std::to_string(domain_id));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("Fast DDS cannot create a publisher or subscriber");
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::topic(const char* name, const fdds::TypeSupport& type) {
  if (auto found = topics_.find(name); found != topics_.end()) return found->second;
  type->setName(wire_type_name(type.get_type_name(), naming_).c_str());
  if (participant_->find_type(type.get_type_name()).empty() &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("Fast DDS cannot register type " + type.get_type_name());
  }
  fdds::Topic* topic =
      participant_->create_topic(wire_topic_name(name, naming_), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error(std::string("Fast DDS cannot create topic ") + name);
  topics_.emplace(name, topic);
  return topic;
}

fdds::DataWriter* Participant::make_writer(fdds::Topic* topic, TopicQos qos, fdds::DataWriterListener* listener) {
  fdds::DataWriter* writer = publisher_->create_datawriter(topic, writer_qos(qos), listener);
  if (writer == nullptr) throw std::runtime_error("Fast DDS cannot create a writer on " + topic->get_name());
  return writer;
}

fdds::DataReader* Participant::make_reader(fdds::Topic* topic, TopicQos qos, fdds::DataReaderListener* listener) {
  fdds::DataReader* reader = subscriber_->create_datareader(topic, reader_qos(qos), listener);
  if (reader == nullptr) throw std::runtime_error("Fast DDS cannot create a reader on " + topic->get_name());
  return reader;
}

std::uint64_t now_unix_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<std::uint64_t>(ts.tv_nsec);
}

}  // namespace afsd::dds
