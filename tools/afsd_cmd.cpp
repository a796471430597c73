// afsd-cmd: sends one command to afsd-feederd over DDS and waits for its reply.
// Exit status: 0 accepted, 1 rejected (the reason on stderr; an SDO abort with its code and text),
// 2 bad arguments, no daemon or no reply in time, 3 DDS or config failure.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <optional>

#include "tools/command_client.hpp"
#include "tools/dds_cli.hpp"
#include "tools/sdo_args.hpp"

namespace afsd {

// Inside namespace afsd so that dds:: means afsd::dds, not Fast DDS's global ::dds.
int run(int argc, char** argv) {
  CLI::App app{"afsd-cmd: send one command to afsd-feederd and report whether it was accepted"};
  tools::DdsCliOptions dds_options;
  tools::add_dds_options(app, dds_options);
  double timeout_s = 5.0;
  std::string sender = tools::default_sender("afsd-cmd");
  app.add_option("--timeout-s", timeout_s, "how long to wait for the daemon and its reply")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--sender", sender, "name the daemon sees and echoes in its reply")->capture_default_str();
  app.require_subcommand(1);
  // --config, --domain-id, --timeout-s, ... are taken before or after the subcommand.
  app.fallthrough();

  msg::FeederCommand command;
  app.add_subcommand("enable", "enable the feeder (drives to Operation Enabled)")->callback([&] {
    command = tools::enable_command();
  });
  app.add_subcommand("disable", "stop in sequence (omega, then U) and disable the drives")->callback([&] {
    command = tools::disable_command();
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
    command = tools::set_command(omega_rpm, mfr_g_s, u_mm_s);
  });

  CLI::App* gap = app.add_subcommand("gap", "set the gap between funnel outlet and base");
  double gap_mm = 0.0;
  gap->add_option("--gap-mm", gap_mm, "gap, mm")->required();
  gap->callback([&] { command = tools::gap_command(gap_mm); });

  CLI::App* powder = app.add_subcommand("powder", "switch to a powder by name (config/powders/<name>.yaml)");
  std::string powder_name;
  powder->add_option("name", powder_name, "powder name, e.g. B")->required();
  powder->callback([&] { command = tools::powder_command(powder_name); });

  app.add_subcommand("clear-jam", "run the jam-clearing manoeuvre and resume")->callback([&] {
    command = tools::clear_jam_command();
  });
  CLI::App* ack = app.add_subcommand("ack-alarm", "acknowledge an alarm");
  std::uint32_t alarm_code = 0;
  ack->add_option("--code", alarm_code, "alarm code to acknowledge (0 = all)")->capture_default_str();
  ack->callback([&] { command = tools::ack_alarm_command(alarm_code); });

  app.add_subcommand("dump",
                     "write the flight recorder's last window (CAN frames, loop samples) to the state directory")
      ->callback([&] { command = tools::dump_command(); });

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
    tools::CommandClient client(target.domain_id, target.profile_file, "afsd-cmd", target.naming);
    const tools::CommandOutcome outcome = client.send(command, sender, std::chrono::duration<double>(timeout_s));
    using Status = tools::CommandOutcome::Status;
    switch (outcome.status) {
      case Status::kNoDaemon:
        std::cerr << "afsd-cmd: no afsd-feederd on domain " << target.domain_id << " within " << timeout_s << " s\n";
        return 2;
      case Status::kNotSent: std::cerr << "afsd-cmd: DDS refused to send the command\n"; return 3;
      case Status::kNoReply:
        std::cerr << "afsd-cmd: no reply to command " << outcome.command_id << " within " << timeout_s << " s\n";
        return 2;
      case Status::kReplied: break;
    }
    const msg::CommandReply& reply = *outcome.reply;
    if (!reply.accepted()) {
      std::cerr << "afsd-cmd: rejected: " << reply.field().c_str() << (reply.field().size() > 0 ? ": " : "")
                << reply.reason().c_str() << '\n';
      return 1;
    }
    if (command.kind() == msg::COMMAND_SDO_READ) {
      std::cout << tools::sdo_value_text(object, sdo_type, reply.sdo_raw(), reply.sdo_value(), reply.sdo_size(),
                                         reply.sdo_text().c_str())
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
