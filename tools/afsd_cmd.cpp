// afsd-cmd: sends one command to afsd-feederd over DDS and waits for its reply.
// Exit status: 0 accepted, 1 rejected (the reason on stderr; an SDO abort with its code and text),
// 2 bad arguments, no daemon or no reply in time, 3 DDS or config failure.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <functional>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "dds/topics.hpp"
#include "idl/commandPubSubTypes.h"

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include "tools/dds_cli.hpp"
#include "tools/sdo_args.hpp"

namespace afsd {

namespace fdds = eprosima::fastdds::dds;

namespace {

std::string default_sender() {
  char host[64] = "host";
  ::gethostname(host, sizeof host - 1);
  return "afsd-cmd@" + std::string(host) + ":" + std::to_string(::getpid());
}

// Unique per sender without coordination: the reply is matched by (sender, command_id).
std::uint64_t new_command_id() {
  std::random_device entropy;
  std::mt19937_64 generator((static_cast<std::uint64_t>(entropy()) << 32) ^ entropy());
  return generator() | 1U;  // never 0, which reads as "unset"
}

using Clock = std::chrono::steady_clock;

// Which participants our command writer and our reply reader have matched. Fast DDS reports a
// matched endpoint's GUID as its instance handle; the first 12 bytes (the GUID prefix) name the
// participant. (get_matched_subscriptions() and friends return "unsupported" in Fast DDS 2.9.)
class MatchedParticipants : public fdds::DataWriterListener, public fdds::DataReaderListener {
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
    for (const auto& p : command_readers_) {
      if (std::find(reply_writers_.begin(), reply_writers_.end(), p) != reply_writers_.end()) return true;
    }
    return false;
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

bool wait_until(Clock::time_point deadline, const std::function<bool()>& condition) {
  while (!condition()) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

// Inside namespace afsd so that dds:: means afsd::dds, not Fast DDS's global ::dds.
int run(int argc, char** argv) {
  CLI::App app{"afsd-cmd: send one command to afsd-feederd and report whether it was accepted"};
  tools::DdsCliOptions dds_options;
  tools::add_dds_options(app, dds_options);
  double timeout_s = 5.0;
  std::string sender = default_sender();
  app.add_option("--timeout-s", timeout_s, "how long to wait for the daemon and its reply")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--sender", sender, "name the daemon sees and echoes in its reply")->capture_default_str();
  app.require_subcommand(1);
  // --config, --domain-id, --timeout-s, ... are taken before or after the subcommand.
  app.fallthrough();

  msg::FeederCommand command;
  app.add_subcommand("enable", "enable the feeder (drives to Operation Enabled)")->callback([&] {
    command.kind(msg::COMMAND_ENABLE);
  });
  app.add_subcommand("disable", "stop in sequence (omega, then U) and disable the drives")->callback([&] {
    command.kind(msg::COMMAND_DISABLE);
  });

  CLI::App* set = app.add_subcommand("set", "set the target: screw speed or mass flow rate, and/or traverse speed");
  std::optional<double> omega_rpm, mfr_g_s, u_mm_s;
  CLI::Option* omega_option = set->add_option("--omega-rpm", omega_rpm, "target screw speed, rpm");
  CLI::Option* mfr_option =
      set->add_option("--mfr-g-s", mfr_g_s, "target mass flow rate, g/s (inverted through the model)");
  omega_option->excludes(mfr_option);
  set->add_option("--u-mm-s", u_mm_s, "target traverse speed, mm/s");
  set->callback([&] {
    if (!omega_rpm && !mfr_g_s && !u_mm_s)
      throw CLI::ValidationError("set", "give --omega-rpm, --mfr-g-s and/or --u-mm-s");
    command.kind(msg::COMMAND_SET);
    command.target_mode(omega_rpm ? msg::TARGET_OMEGA : mfr_g_s ? msg::TARGET_MFR : msg::TARGET_NONE);
    command.omega_target_rpm(omega_rpm.value_or(0.0));
    command.mfr_target_g_s(mfr_g_s.value_or(0.0));
    command.u_target_given(u_mm_s.has_value());
    command.u_target_mm_s(u_mm_s.value_or(0.0));
  });

  CLI::App* gap = app.add_subcommand("gap", "set the gap between funnel outlet and base");
  double gap_mm = 0.0;
  gap->add_option("--gap-mm", gap_mm, "gap, mm")->required();
  gap->callback([&] {
    command.kind(msg::COMMAND_SET_GAP);
    command.gap_mm(gap_mm);
  });

  CLI::App* powder = app.add_subcommand("powder", "switch to a powder by name (config/powders/<name>.yaml)");
  std::string powder_name;
  powder->add_option("name", powder_name, "powder name, e.g. B")->required();
  powder->callback([&] {
    command.kind(msg::COMMAND_SET_POWDER);
    command.powder_name(powder_name);
  });

  app.add_subcommand("clear-jam", "run the jam-clearing manoeuvre and resume")->callback([&] {
    command.kind(msg::COMMAND_CLEAR_JAM);
  });
  CLI::App* ack = app.add_subcommand("ack-alarm", "acknowledge an alarm");
  std::uint32_t alarm_code = 0;
  ack->add_option("--code", alarm_code, "alarm code to acknowledge (0 = all)")->capture_default_str();
  ack->callback([&] {
    command.kind(msg::COMMAND_ACK_ALARM);
    command.alarm_code(alarm_code);
  });

  app.add_subcommand("dump",
                     "write the flight recorder's last window (CAN frames, loop samples) to the state directory")
      ->callback([&] { command.kind(msg::COMMAND_DUMP); });

  // Commissioning through the daemon, which owns the bus (docs/architecture.md section 6.3).
  CLI::App* sdo = app.add_subcommand("sdo", "read or write one object of a drive by SDO, through the daemon");
  sdo->require_subcommand(1);
  std::string node_text, object_text, value_text, type_text;
  CLI::App* sdo_read = sdo->add_subcommand("read", "read NODE INDEX[:SUB] (0x6060, 6060h:0 or Delta's P1-01)");
  sdo_read->add_option("node", node_text, "the drive's CANopen node ID")->required();
  sdo_read->add_option("index", object_text, "INDEX[:SUB]: 0x6060, 6060h:1, or an ASD-A2 parameter P1-01")->required();
  sdo_read->add_option("--type", type_text, "read the answer as u8|u16|u32|i8|i16|i32 (default: unsigned)");
  CLI::App* sdo_write = sdo->add_subcommand("write", "write NODE INDEX[:SUB] VALUE --type T (only while disabled)");
  sdo_write->add_option("node", node_text, "the drive's CANopen node ID")->required();
  sdo_write->add_option("index", object_text, "INDEX[:SUB]: 0x6060, 6060h:1, or an ASD-A2 parameter P1-01")->required();
  sdo_write->add_option("value", value_text, "the value, decimal or hex (0x.., ..h)")->required();
  sdo_write->add_option("--type", type_text, "u8|u16|u32|i8|i16|i32: the object's data type")->required();
  CLI::App* nmt = app.add_subcommand("nmt", "NMT command to one drive, through the daemon");
  nmt->require_subcommand(1);
  CLI::App* nmt_reset =
      nmt->add_subcommand("reset", "NMT reset node NODE; the daemon boots it again (only while disabled)");
  nmt_reset->add_option("node", node_text, "the drive's CANopen node ID")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  tools::SdoObject object;
  dds::SdoType sdo_type = dds::SdoType::kNone;
  try {
    if (sdo_read->parsed() || sdo_write->parsed()) {
      command.kind(sdo_read->parsed() ? msg::COMMAND_SDO_READ : msg::COMMAND_SDO_WRITE);
      command.node_id(tools::parse_node(node_text));
      object = tools::parse_sdo_object(object_text);
      if (!type_text.empty()) sdo_type = tools::parse_sdo_type(type_text);
      command.sdo_index(object.index);
      command.sdo_sub(object.sub);
      command.sdo_type(static_cast<msg::SdoType>(sdo_type));
      if (sdo_write->parsed()) command.sdo_value(tools::parse_sdo_value(value_text, sdo_type));
    } else if (nmt_reset->parsed()) {
      command.kind(msg::COMMAND_NMT_RESET);
      command.node_id(tools::parse_node(node_text));
    }
  } catch (const tools::ArgumentError& e) {
    std::cerr << "afsd-cmd: " << e.what() << '\n';
    return 2;
  }
  if (powder_name.size() > 32 || sender.size() > 64) {
    std::cerr << "afsd-cmd: the powder name is limited to 32 characters and --sender to 64\n";
    return 3;
  }

  try {
    const tools::DdsTarget target = tools::resolve_dds_target(dds_options);
    // Outlives the participant: its entities call it until they are gone.
    MatchedParticipants matched_participants;
    dds::Participant participant(target.domain_id, target.profile_file, "afsd-cmd");
    fdds::DataWriter* writer = participant.make_writer<msg::FeederCommandPubSubType>(
        dds::kCommandTopic, dds::TopicQos::kCommand, &matched_participants);
    fdds::DataReader* reader = participant.make_reader<msg::CommandReplyPubSubType>(
        dds::kCommandReplyTopic, dds::TopicQos::kReply, &matched_participants);

    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
    // The command topic is volatile: a command written before the daemon's reader is matched would
    // be lost. Monitors read the command topic too, so any match is not enough: wait for a command
    // reader in a participant that also writes replies, i.e. a daemon. Replies are transient-local,
    // so our reader may still match after the daemon answers.
    const bool matched = wait_until(deadline, [&] { return matched_participants.daemon_matched(); });
    if (!matched) {
      std::cerr << "afsd-cmd: no afsd-feederd on domain " << target.domain_id << " within " << timeout_s << " s\n";
      return 2;
    }

    command.command_id(new_command_id());
    command.sender(sender);
    command.time_unix_ns(dds::now_unix_ns());
    if (!writer->write(&command)) {
      std::cerr << "afsd-cmd: DDS refused to send the command\n";
      return 3;
    }

    std::optional<msg::CommandReply> reply;
    wait_until(deadline, [&] {
      msg::CommandReply candidate;
      fdds::SampleInfo info;
      while (reader->take_next_sample(&candidate, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && candidate.command_id() == command.command_id() &&
            candidate.sender() == command.sender()) {
          reply = candidate;
        }
      }
      return reply.has_value();
    });
    if (!reply) {
      std::cerr << "afsd-cmd: no reply to command " << command.command_id() << " within " << timeout_s << " s\n";
      return 2;
    }
    if (!reply->accepted()) {
      std::cerr << "afsd-cmd: rejected: " << reply->field().c_str() << (reply->field().size() > 0 ? ": " : "")
                << reply->reason().c_str() << '\n';
      return 1;
    }
    if (command.kind() == msg::COMMAND_SDO_READ) {
      std::cout << tools::sdo_value_text(object, sdo_type, reply->sdo_raw(), reply->sdo_value(), reply->sdo_size(),
                                         reply->sdo_text().c_str())
                << '\n';
    } else {
      std::cout << "accepted\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "afsd-cmd: " << e.what() << '\n';
    return 3;
  }
}

}  // namespace afsd

int main(int argc, char** argv) { return afsd::run(argc, argv); }
