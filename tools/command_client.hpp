// Sending operator commands to afsd-feederd over DDS and waiting for the reply: afsd-cmd's one
// command, afsd-web's commands from the page. The daemon validates every field; this only builds the
// command and matches the reply to it by (sender, command_id).
#pragma once

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "dds/topics.hpp"
#include "idl/command.h"

namespace afsd::tools {

// The commands as afsd-cmd's subcommands build them (kind and its fields; id, sender, time unset).
msg::FeederCommand enable_command();
msg::FeederCommand disable_command();
// At least one of the three; omega and MFR exclude each other (the caller checks).
msg::FeederCommand set_command(std::optional<double> omega_rpm, std::optional<double> mfr_g_s,
                               std::optional<double> u_mm_s);
msg::FeederCommand gap_command(double gap_mm);
msg::FeederCommand powder_command(const std::string& name);
msg::FeederCommand clear_jam_command();
msg::FeederCommand ack_alarm_command(std::uint32_t alarm_code);  // 0: all
msg::FeederCommand dump_command();

// "afsd-cmd@HOST:PID" for program "afsd-cmd".
std::string default_sender(const std::string& program);

struct CommandOutcome {
  enum class Status { kReplied, kNoDaemon, kNoReply, kNotSent };
  Status status = Status::kNotSent;
  std::optional<msg::CommandReply> reply;  // with kReplied
  std::uint64_t command_id = 0;
};

// A participant with a command writer and a reply reader. send() is safe from several threads: one
// command at a time.
class CommandClient {
 public:
  // Throws std::runtime_error when the participant or its endpoints cannot be made.
  CommandClient(long domain_id, const std::string& profile_file, const std::string& participant_name,
                dds::Naming naming);
  ~CommandClient();
  CommandClient(const CommandClient&) = delete;
  CommandClient& operator=(const CommandClient&) = delete;

  // Waits (up to timeout) for a daemon to be matched, sends `command` under a fresh id from `sender`
  // and waits for its reply in what is left of the timeout.
  CommandOutcome send(msg::FeederCommand command, const std::string& sender, std::chrono::duration<double> timeout);

 private:
  class MatchedParticipants;
  std::unique_ptr<MatchedParticipants> matched_;  // outlives the participant, whose endpoints call it
  std::unique_ptr<dds::Participant> participant_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;  // one command at a time: the reply reader is shared
};

}  // namespace afsd::tools
