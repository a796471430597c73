#include "tools/command_client.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <functional>
#include <random>
#include <thread>
#include <vector>

#include "idl/commandPubSubTypes.h"

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

namespace afsd::tools {

namespace fdds = eprosima::fastdds::dds;

msg::FeederCommand enable_command() {
  msg::FeederCommand c;
  c.kind(msg::COMMAND_ENABLE);
  return c;
}

msg::FeederCommand disable_command() {
  msg::FeederCommand c;
  c.kind(msg::COMMAND_DISABLE);
  return c;
}

msg::FeederCommand set_command(std::optional<double> omega_rpm, std::optional<double> mfr_g_s,
                               std::optional<double> u_mm_s) {
  msg::FeederCommand c;
  c.kind(msg::COMMAND_SET);
  c.target_mode(omega_rpm ? msg::TARGET_OMEGA : mfr_g_s ? msg::TARGET_MFR : msg::TARGET_NONE);
  c.omega_target_rpm(omega_rpm.value_or(0.0));
  c.mfr_target_g_s(mfr_g_s.value_or(0.0));
  c.u_target_given(u_mm_s.has_value());
  c.u_target_mm_s(u_mm_s.value_or(0.0));
  return c;
}

msg::FeederCommand gap_command(double gap_mm) {
  msg::FeederCommand c;
  c.kind(msg::COMMAND_SET_GAP);
  c.gap_mm(gap_mm);
  return c;
}

msg::FeederCommand powder_command(const std::string& name) {
  msg::FeederCommand c;
  c.kind(msg::COMMAND_SET_POWDER);
  c.powder_name(name);
  return c;
}

msg::FeederCommand clear_jam_command() {
  msg::FeederCommand c;
  c.kind(msg::COMMAND_CLEAR_JAM);
  return c;
}

msg::FeederCommand ack_alarm_command(std::uint32_t alarm_code) {
  msg::FeederCommand c;
  c.kind(msg::COMMAND_ACK_ALARM);
  c.alarm_code(alarm_code);
  return c;
}

msg::FeederCommand dump_command() {
  msg::FeederCommand c;
  c.kind(msg::COMMAND_DUMP);
  return c;
}

std::string default_sender(const std::string& program) {
  char host[64] = "host";
  ::gethostname(host, sizeof host - 1);
  return program + "@" + std::string(host) + ":" + std::to_string(::getpid());
}

namespace {

// Unique per sender without coordination: the reply is matched by (sender, command_id).
std::uint64_t new_command_id() {
  std::random_device entropy;
  std::mt19937_64 generator((static_cast<std::uint64_t>(entropy()) << 32) ^ entropy());
  return generator() | 1U;  // never 0, which reads as "unset"
}

using Clock = std::chrono::steady_clock;

bool wait_until(Clock::time_point deadline, const std::function<bool()>& condition) {
  while (!condition()) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

// Which participants our command writer and our reply reader have matched. Fast DDS reports a
// matched endpoint's GUID as its instance handle; the first 12 bytes (the GUID prefix) name the
// participant. (get_matched_subscriptions() and friends return "unsupported" in Fast DDS 2.9.)
class CommandClient::MatchedParticipants : public fdds::DataWriterListener, public fdds::DataReaderListener {
 public:
  using Prefix = std::array<std::uint8_t, 12>;

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& status) override {
    update(command_readers_, status.last_subscription_handle, status.current_count_change);
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) override {
    update(reply_writers_, status.last_publication_handle, status.current_count_change);
  }

  // True once a participant both reads commands and writes replies: a daemon, not a monitor.
  bool daemon_matched() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::any_of(command_readers_.begin(), command_readers_.end(), [&](const Prefix& p) {
      return std::find(reply_writers_.begin(), reply_writers_.end(), p) != reply_writers_.end();
    });
  }

 private:
  void update(std::vector<Prefix>& set, const fdds::InstanceHandle_t& handle, int change) {
    Prefix prefix;
    for (std::size_t i = 0; i < prefix.size(); ++i) prefix[i] = handle.value[i];
    std::lock_guard<std::mutex> lock(mutex_);
    const auto at = std::find(set.begin(), set.end(), prefix);
    if (change > 0 && at == set.end()) set.push_back(prefix);
    if (change < 0 && at != set.end()) set.erase(at);
  }

  std::mutex mutex_;
  std::vector<Prefix> command_readers_;
  std::vector<Prefix> reply_writers_;
};

CommandClient::CommandClient(long domain_id, const std::string& profile_file, const std::string& participant_name,
                             dds::Naming naming)
    : matched_(std::make_unique<MatchedParticipants>()),
      participant_(std::make_unique<dds::Participant>(domain_id, profile_file, participant_name, naming)) {
  writer_ = participant_->make_writer<msg::FeederCommandPubSubType>(dds::kCommandTopic, dds::TopicQos::kCommand,
                                                                    matched_.get());
  reader_ = participant_->make_reader<msg::CommandReplyPubSubType>(dds::kCommandReplyTopic, dds::TopicQos::kReply,
                                                                   matched_.get());
}

// Here, where MatchedParticipants is complete; members go in reverse order, the participant first.
CommandClient::~CommandClient() = default;

CommandOutcome CommandClient::send(msg::FeederCommand command, const std::string& sender,
                                   std::chrono::duration<double> timeout) {
  std::lock_guard<std::mutex> lock(mutex_);
  CommandOutcome outcome;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  // The command topic is volatile: a command written before the daemon's reader is matched would
  // be lost. Monitors read the command topic too, so any match is not enough: wait for a command
  // reader in a participant that also writes replies, i.e. a daemon. Replies are transient-local,
  // so our reader may still match after the daemon answers.
  if (!wait_until(deadline, [&] { return matched_->daemon_matched(); })) {
    outcome.status = CommandOutcome::Status::kNoDaemon;
    return outcome;
  }
  command.command_id(new_command_id());
  command.sender(sender);
  command.time_unix_ns(dds::now_unix_ns());
  outcome.command_id = command.command_id();
  if (!writer_->write(&command)) {
    outcome.status = CommandOutcome::Status::kNotSent;
    return outcome;
  }
  wait_until(deadline, [&] {
    msg::CommandReply candidate;
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&candidate, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && candidate.command_id() == command.command_id() && candidate.sender() == command.sender()) {
        outcome.reply = candidate;
      }
    }
    return outcome.reply.has_value();
  });
  outcome.status = outcome.reply ? CommandOutcome::Status::kReplied : CommandOutcome::Status::kNoReply;
  return outcome;
}

}  // namespace afsd::tools
