// Commissioning through the daemon, which owns the bus (docs/architecture.md sections 6.3 and 6.4):
// afsd-cmd sdo read / write and nmt reset over real DDS to afsd-feederd as a process, the drive
// identity on afsd/drive_identity, and the event log's record of each write with its sender. Built
// twice:
//   test_daemon_commissioning (integration): can.interface sim, the drives simulated in-process;
//   test_daemon_commissioning_hil (hil, AFSD_DAEMON_HIL): inside User-Mode Linux on real vcan0 with
//   afsd-sim-drive, plus the CAN error counters from error frames and the daemon's bus-off restart.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <string>
#include <vector>

#include "daemon/alarm_codes.hpp"
#include "tests/support/daemon_fixture.hpp"

namespace {

using namespace afsd::test;
using nlohmann::json;
namespace alarm_code = afsd::daemon::alarm_code;

// The daemon's event log as far as it has written it.
std::vector<json> events(const fs::path& state_dir) { return read_samples(state_dir / "events.jsonl"); }

class Commissioning : public Daemon {
 protected:
  // The events of `kind` once one of them satisfies `wanted`, waiting for the log's next fsync
  // batches (up to `timeout_s`); empty when none did.
  std::vector<json> wait_for_events(const std::string& kind, const std::function<bool(const json&)>& wanted,
                                    double timeout_s = 10.0) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      std::vector<json> of_kind;
      for (const json& e : events(state_dir())) {
        if (e.value("kind", "") == kind) of_kind.push_back(e);
      }
      for (const json& e : of_kind) {
        if (wanted(e)) return of_kind;
      }
      if (std::chrono::steady_clock::now() > until) return {};
      sleep_s(0.1);
    }
  }
  // afsd-cmd `args` again while the daemon refuses because it is booting the drives (after an NMT
  // reset it boots and enables them first), up to `timeout_s`; the first other answer.
  ProcessResult once_booted(const std::vector<std::string>& args, double timeout_s = 60.0) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      ProcessResult r = cmd(args);
      if (r.exit_code != 1 || r.err.find("booting") == std::string::npos) return r;
      if (std::chrono::steady_clock::now() > until) return r;
      sleep_s(0.2);
    }
  }
};

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Read, write and read back, an abort with its CiA 301 text, a refused write while feeding, and an
// NMT reset after which the master boots the drive again (its boot script's values return). In User-
// Mode Linux this is the HIL test of commissioning: the same commands over vcan0 to afsd-sim-drive.
TEST_F(Commissioning, SdoReadWriteAndNmtResetThroughTheDaemon) {
  // Every system call in the guest is a ptrace round trip: afsd-sim-drive's answer can take longer
  // than the rig's 100 ms (as in tests/drivers/hil_test.cpp).
  if (kHil) set("canopen.sdo_timeout_ms", 500);
  start();
  start_monitor();
  const auto p101 = cmd({"sdo", "read", "1", "P1-01", "--type", "u16"});
  EXPECT_EQ(p101.exit_code, 0) << p101.err;
  EXPECT_TRUE(has(p101.out, "0x2101:0 (P1-01) = 12 (0x000C, u16)")) << p101.out;  // 0x0C: CANopen mode
  const auto missing = cmd({"sdo", "read", "1", "0x2FFF"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_TRUE(has(missing.err, "node 1, object 0x2FFF:0: SDO abort 0x06020000: object does not exist")) << missing.err;
  const auto write = cmd({"sdo", "write", "1", "0x6083", "500", "--type", "u32"});
  EXPECT_EQ(write.exit_code, 0) << write.err;
  const auto back = cmd({"sdo", "read", "1", "6083h:0"});
  EXPECT_TRUE(has(back.out, "0x6083:0 = 500 (0x000001F4, 4 bytes)")) << back.out << back.err;
#ifndef AFSD_DAEMON_HIL  // fewer commands in the guest, where each afsd-cmd's discovery takes seconds
  const auto name = cmd({"sdo", "read", "2", "0x1008"});
  EXPECT_EQ(name.exit_code, 0) << name.err;
  EXPECT_TRUE(has(name.out, "0x1008:0 = 'ASDA-A2 (simulated traverse)'")) << name.out;
  const auto wrong_size = cmd({"sdo", "write", "1", "0x6083", "5", "--type", "u8"});
  EXPECT_EQ(wrong_size.exit_code, 1);
  EXPECT_TRUE(has(wrong_size.err, "SDO abort 0x06070010")) << wrong_size.err;
  ok({"enable"});
  const auto while_enabled = cmd({"sdo", "write", "1", "0x6083", "300", "--type", "u32"});
  EXPECT_EQ(while_enabled.exit_code, 1);
  EXPECT_TRUE(has(while_enabled.err, "the feeder is enabled: disable it (afsd-cmd disable)")) << while_enabled.err;
  const auto reset_while_enabled = cmd({"nmt", "reset", "1"});
  EXPECT_EQ(reset_while_enabled.exit_code, 1);
  EXPECT_TRUE(has(reset_while_enabled.err, "the feeder is enabled")) << reset_while_enabled.err;
  ok({"disable"});
#endif

  const std::size_t before_reset = monitor_samples().size();
  ok({"nmt", "reset", "1"});
  // The reset brought the drive's defaults back; the boot wrote 0x6083 from the config again. The
  // read waits until the daemon has booted and enabled the drives again.
  const auto after_reset = once_booted({"sdo", "read", "1", "0x6083", "--type", "u32"});
  EXPECT_EQ(after_reset.exit_code, 0) << after_reset.err;
  EXPECT_TRUE(has(after_reset.out, "0x6083:0 = 200 (0x000000C8, u32)")) << after_reset.out;
  EXPECT_TRUE(wait_for_sample_from(
      before_reset, "drive_identity", [](const json& s) { return s["node_id"] == 1; }, 60.0))
      << "no identity of node 1 from its boot after the reset";

  // Every write and its result are in the event log with the sender; the reset too.
  const auto sdo_events = wait_for_events("sdo", [](const json& e) {
    return e["command"] == "sdo_write" && e["object"] == "0x6083:0" && e["value"] == 500 && e["done"] == true &&
           e["type"] == "u32" && e["node_id"] == 1;
  });
  ASSERT_FALSE(sdo_events.empty()) << "the write of 500 is not in the event log as done";
  bool abort_logged = false;
  for (const json& e : sdo_events) {
    EXPECT_TRUE(e.value("sender", "").starts_with("afsd-cmd@")) << e.dump();
    EXPECT_FALSE(e.value("sender_guid", "").empty()) << e.dump();
    abort_logged |= e["object"] == "0x2FFF:0" && e["done"] == false && e["abort_code"] == "0x06020000" &&
                    has(e.value("abort_text", ""), "object does not exist");
  }
  EXPECT_TRUE(abort_logged) << "the aborted read is not in the event log";
  const auto commands = wait_for_events("command", [](const json& e) { return e["command"] == "nmt_reset"; });
  EXPECT_FALSE(commands.empty()) << "the NMT reset is not in the event log";
#ifndef AFSD_DAEMON_HIL
  bool refused_write = false;
  for (const json& e : commands) {
    refused_write |= e["command"] == "sdo_write" && e["accepted"] == false && has(e.value("reason", ""), "enabled");
  }
  EXPECT_TRUE(refused_write) << "the write refused while enabled is not in the event log";
#endif
}

#ifndef AFSD_DAEMON_HIL

// Bad arguments are refused before anything goes on DDS: exit 2, the argument and what is allowed.
TEST_F(Commissioning, BadArgumentsExitTwoNamingTheArgumentAndTheRange) {
  write_config();  // no daemon needed: nothing is sent
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"sdo", "read", "0", "0x6060"}, "NODE '0': not a CANopen node ID; allowed 1 .. 127"},
      {{"sdo", "read", "1", "0xZZ"}, "INDEX '0xZZ': not an object; allowed 0x0001 .. 0xFFFF"},
      {{"sdo", "read", "1", "P9-01"}, "allowed Px-yy with group x 0 .. 7 and number yy 00 .. 99"},
      {{"sdo", "write", "1", "P1-01", "70000", "--type", "u16"}, "VALUE '70000': out of range; allowed 0 .. 65535"},
      {{"sdo", "write", "1", "P1-01", "1", "--type", "u12"}, "--type 'u12': unknown data type; allowed u8, u16"},
      {{"sdo", "write", "1", "P1-01", "1"}, "--type is required"},
      {{"nmt", "reset", "200"}, "NODE '200'"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = cmd(args);
    EXPECT_EQ(r.exit_code, 2) << args[1] << " " << args[2] << ": " << r.err;
    EXPECT_TRUE(has(r.err, message)) << r.err;
  }
}

// What each drive answered at boot (0x1018, 0x1008) is on afsd/drive_identity, for a monitor that
// starts late too (transient-local), and on afsd-monitor's screen.
TEST_F(Commissioning, DriveIdentityIsOnDdsAndInTheMonitor) {
  start();
  start_monitor();
  const auto identity_of = [](const std::vector<json>& samples, int node) -> std::optional<json> {
    for (const json& s : of_topic(samples, "drive_identity")) {
      if (s["node_id"] == node) return s;
    }
    return std::nullopt;
  };
  ASSERT_TRUE(wait_for([&](const std::vector<json>& s) { return identity_of(s, 1) && identity_of(s, 2); }, 20.0))
      << "no identity of both drives";
  const json screw = *identity_of(monitor_samples(), 1);
  EXPECT_EQ(screw["role"], "screw");
  EXPECT_EQ(screw["vendor_id"], 0x1DD);
  EXPECT_EQ(screw["product_code"], 0xA2000);
  EXPECT_EQ(screw["serial_number"], 1);
  EXPECT_EQ(screw["device_name"], "ASDA-A2 (simulated screw)");
  const json traverse = *identity_of(monitor_samples(), 2);
  EXPECT_EQ(traverse["role"], "traverse");
  EXPECT_EQ(traverse["serial_number"], 2);
  // The screen: once the monitor has all it waits for, the identity lines are among them.
  ProcessResult screen;
  for (int tries = 0; tries < 10 && !has(screen.out, "serial 2"); ++tries) {
    screen = run_process({kBin + "/afsd-monitor", "--config", config(), "--once"});
  }
  EXPECT_TRUE(has(screen.out, "node   1 screw    vendor 0x000001DD  product 0x000A2000")) << screen.out;
  EXPECT_TRUE(has(screen.out, "serial 2  'ASDA-A2 (simulated traverse)'")) << screen.out;
  EXPECT_TRUE(has(screen.out, "CAN error counters: not reported")) << screen.out;  // the in-process bus has none
}

#else

// Error frames as a controller sends them, written onto vcan0 by a raw socket of the test's (vcan
// passes them to every socket with an error filter, as a controller's driver does): their bus state
// and TEC / REC (data[6], data[7]) reach afsd/loop_health.
TEST_F(Commissioning, ErrorCountersAndBusStateFromErrorFramesOnLoopHealth) {
  start();
  start_monitor();
  const auto last_health = [this] {
    const auto health = of_topic(monitor_samples(), "loop_health");
    return health.empty() ? std::string("none") : health.back().dump();
  };
  // The monitor has matched the daemon (discovery in a loaded guest takes seconds, or minutes).
  ASSERT_TRUE(wait_for_sample(
      "loop_health", [](const json&) { return true; }, 120.0))
      << "no loop_health at all";
  inject_error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 97, 12);
  EXPECT_TRUE(wait_for_sample(
      "loop_health",
      [](const json& h) {
        return h["bus_state"] == "error_warning" && h["error_counters_known"] == true && h["tx_error_count"] == 97 &&
               h["rx_error_count"] == 12;
      },
      30.0))
      << "TEC 97 / REC 12 and error-warning not on loop_health; the last: " << last_health();
  inject_error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE, 130, 12);
  EXPECT_TRUE(wait_for_sample(
      "loop_health", [](const json& h) { return h["bus_state"] == "error_passive" && h["tx_error_count"] == 130; },
      30.0))
      << last_health();
  inject_error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_ACTIVE, 20, 3);
  EXPECT_TRUE(wait_for_sample(
      "loop_health", [](const json& h) { return h["bus_state"] == "error_active" && h["tx_error_count"] == 20; }, 30.0))
      << last_health();
}

// can.bus_off_restart_ms: after that long in bus-off the daemon restarts the interface itself (vcan:
// link down and up; a CAN controller: IFLA_CAN_RESTART), logs it, raises 0xA01A and counts it on
// loop_health, and the bus is error-active again (what an operator's enable does then is
// vcan.Daemon.BusOffSafeStopsAndTheOperatorRestartsAfterRecovery's). No afsd-cmd: its discovery in a
// loaded guest takes longer than the rest of the test.
TEST_F(Commissioning, BusOffRestartByTheDaemon) {
  set("can.bus_off_restart_ms", 500);
  start();
  start_monitor();
  ASSERT_TRUE(wait_for_sample(
      "loop_health", [](const json&) { return true; }, 120.0))
      << "no loop_health at all";
  inject_error_frame(CAN_ERR_BUSOFF);
  EXPECT_TRUE(wait_for_sample(
      "loop_health", [](const json& h) { return h["bus_off_restarts"] == 1 && h["bus_state"] == "error_active"; },
      60.0))
      << "the daemon did not restart vcan0 after bus-off";
  const auto restarts = wait_for_events("can", [](const json& e) { return e.value("event", "") == "bus_off_restart"; });
  ASSERT_EQ(restarts.size(), 1u);
  EXPECT_EQ(restarts[0]["ok"], true) << restarts[0].dump();
  EXPECT_EQ(restarts[0]["method"], "link down/up") << restarts[0].dump();
  // The alarm travels on its own topic, so it may come after loop_health's sample: waited for.
  EXPECT_TRUE(wait_for_sample_from(
      0, "alarm",
      [](const json& a) {
        return a["code"].get<std::uint32_t>() == alarm_code::kBusOffRestart && a["severity"] == "warning" &&
               a["message"].get<std::string>().find("the daemon restarted it (link down/up, restart 1)") !=
                   std::string::npos;
      },
      30.0))
      << "no alarm 0xA01A for the restart";
}

#endif

}  // namespace
