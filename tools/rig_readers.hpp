// A DDS participant reading every afsd topic, each sample handed to its callback on Fast DDS's
// listener thread: what afsd-monitor and afsd-web watch the daemon through.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dds/topics.hpp"
#include "idl/alarm.h"
#include "idl/command.h"
#include "idl/dem.h"
#include "idl/drive.h"
#include "idl/feeder.h"
#include "idl/health.h"
#include "tools/dds_listener.hpp"

namespace afsd::tools {

// A topic whose callback is empty is not read.
struct RigCallbacks {
  std::function<void(const msg::DriveState&)> drive_state;
  std::function<void(const msg::DriveIdentity&)> drive_identity;
  std::function<void(const msg::FeederSetpoint&)> setpoint;
  std::function<void(const msg::FeederPrediction&)> prediction;
  std::function<void(const msg::DemResult&)> dem_result;
  std::function<void(const msg::Alarm&)> alarm;
  std::function<void(const msg::LoopHealth&)> loop_health;
  std::function<void(const msg::FeederConfiguration&)> configuration;
  std::function<void(const msg::FeederCommand&)> command;
  std::function<void(const msg::CommandReply&)> command_reply;
};

class RigReaders {
 public:
  // Joins the domain and subscribes. A topic this identity may not read (DDS Security permissions,
  // e.g. the command channel for a read-only monitor) is left out and named to `left_out`; the rest
  // still works. Throws std::runtime_error when the participant cannot be made.
  RigReaders(long domain_id, const std::string& profile_file, const std::string& participant_name, dds::Naming naming,
             const RigCallbacks& callbacks, const std::function<void(const std::string&)>& left_out);
  RigReaders(const RigReaders&) = delete;
  RigReaders& operator=(const RigReaders&) = delete;

  // How many topics are read.
  int readers() const { return readers_; }

 private:
  template <typename PubSubType, typename Msg>
  void subscribe(const char* topic, dds::TopicQos qos, const std::function<void(const Msg&)>& callback,
                 const std::function<void(const std::string&)>& left_out);

  // The listeners outlive the participant: its readers call them until they are gone.
  std::vector<std::unique_ptr<eprosima::fastdds::dds::DataReaderListener>> listeners_;
  std::unique_ptr<dds::Participant> participant_;
  int readers_ = 0;
};

}  // namespace afsd::tools
