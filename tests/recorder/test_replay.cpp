// afsd-replay's pieces: the candump log reader (every form the format has, every error located) and
// the replay engine on a trace built with the CANopen encoders: drive states, EMCYs, a lost heartbeat
// and a jam as the daemon would see them.
#include <gtest/gtest.h>

#include <sstream>

#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/from_config.hpp"
#include "tools/replay/candump_log.hpp"
#include "tools/replay/replayer.hpp"

namespace {

using afsd::replay::LoggedFrame;
using afsd::replay::parse_candump_line;

TEST(CandumpLog, ReadsEveryFormOfTheLine) {
  std::string error;
  auto f = parse_candump_line("(1797446553.559506) can0 181#3702E8030000 R", error);
  ASSERT_TRUE(f) << error;
  EXPECT_EQ(f->time_unix_ns, 1797446553559506000);
  EXPECT_EQ(f->interface, "can0");
  EXPECT_EQ(f->frame.id, 0x181u);
  EXPECT_EQ(f->frame.len, 6);
  EXPECT_EQ(f->frame.data[2], 0xE8);
  EXPECT_EQ(f->direction, 'R');
  f = parse_candump_line("(0.000001) vcan0 080#", error);  // plain candump -L: no direction
  ASSERT_TRUE(f) << error;
  EXPECT_EQ(f->frame.len, 0);
  EXPECT_EQ(f->direction, '?');
  f = parse_candump_line("(1.000000) can0 1ABCDEF0#DE.AD.BE.EF T", error);
  ASSERT_TRUE(f) << error;
  EXPECT_TRUE(f->frame.extended);
  EXPECT_EQ(f->frame.id, 0x1ABCDEF0u);
  EXPECT_EQ(f->frame.len, 4);
  f = parse_candump_line("(1.000000) can0 701#R", error);
  ASSERT_TRUE(f) << error;
  EXPECT_TRUE(f->frame.rtr);
  f = parse_candump_line("(1.000000) can0 701#R2\r", error);
  ASSERT_TRUE(f) << error;
  EXPECT_EQ(f->frame.len, 2);
}

TEST(CandumpLog, RefusesBadLinesSayingWhatIsWrong) {
  const std::pair<const char*, const char*> cases[] = {
      {"181#00", "no timestamp"},
      {"(1.5) can0 181#00", "six digits"},
      {"(99999999999.000000) can0 181#00", "out of range: at most 9223372035 seconds"},  // overflowed int64 ns
      {"(1.000000)", "no interface"},
      {"(1.000000) can0 18100", "no frame"},
      {"(1.000000) can0 18#00", "bad CAN ID"},
      {"(1.000000) can0 G81#00", "not hexadecimal"},
      {"(1.000000) can0 800#00", "out of range"},
      {"(1.000000) can0 181#0", "hex byte pairs"},
      {"(1.000000) can0 181#001122334455667788", "more than 8"},
      {"(1.000000) can0 181##1DEAD", "CAN FD"},
      {"(1.000000) can0 181#R9", "remote frame"},
      {"(1.000000) can0 181#00 X", "only R"},
      {"(1.000000) can0 181#00 R extra", "after the direction"},
  };
  for (const auto& [line, problem] : cases) {
    std::string error;
    EXPECT_FALSE(parse_candump_line(line, error)) << line;
    EXPECT_NE(error.find(problem), std::string::npos) << line << " -> " << error;
  }
  std::istringstream log("(1.000000) can0 080# T\n\n(1.000002) can0 181#zz R\n");
  try {
    afsd::replay::read_candump_log(log, "trace.log");
    FAIL() << "no error";
  } catch (const afsd::replay::LogFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("trace.log:3: bad data"), std::string::npos) << e.what();
  }
}

// A trace as the daemon and the drives put it on the bus, built with the encoders.
class ReplayTrace : public ::testing::Test {
 protected:
  ReplayTrace()
      : config_(afsd::config::load_feeder_config(std::string(AFSD_SOURCE_DIR) + "/config/afsd-feeder.yaml")),
        screw_(afsd::drivers::screw_profile(config_)),
        layout_(afsd::asda_a2::pdo_layout(screw_)) {}

  LoggedFrame at(double t_s, const afsd::can::Frame& f) const {
    LoggedFrame l;
    l.time_unix_ns = 1'797'446'553'000'000'000 + static_cast<std::int64_t>(t_s * 1e9);
    l.frame = f;
    return l;
  }
  afsd::can::Frame pdo(const afsd::canopen::PdoMapping& m, std::initializer_list<std::uint32_t> values) const {
    afsd::can::Frame f;
    std::vector<std::uint32_t> v(values);
    afsd::canopen::pack_pdo(m, v.data(), f, 1);
    return f;
  }
  const afsd::canopen::PdoMapping& mapping(bool rpdo, std::uint8_t number) const {
    for (const auto& m : rpdo ? layout_.rpdos : layout_.tpdos) {
      if (m.number == number) return m;
    }
    throw std::logic_error("no such PDO");
  }
  // One SYNC period of the screw drive at `t_s`: the daemon's target, SYNC, the drive's answer.
  void period(afsd::replay::Replayer& r, double t_s, double cmd_rpm, double rpm, double torque_percent,
              std::uint16_t statusword = 0x0237) const {
    const auto units = [&](double v) {
      return static_cast<std::uint32_t>(afsd::asda_a2::output_rpm_to_units(screw_, v));
    };
    r.feed(at(t_s, pdo(mapping(true, 1), {0x000F, units(cmd_rpm)})));
    r.feed(at(t_s, afsd::canopen::encode_sync()));
    r.feed(at(t_s + 0.0005, pdo(mapping(false, 1), {statusword, units(rpm)})));
    const auto torque = static_cast<std::uint32_t>(
        static_cast<std::uint16_t>(static_cast<std::int16_t>(torque_percent / screw_.torque_unit_percent)));
    r.feed(at(t_s + 0.0005, pdo(mapping(false, 2), {torque, 0, 3})));
  }

  afsd::config::FeederConfig config_;
  afsd::asda_a2::Profile screw_;
  afsd::ds402::Cia402Layout layout_;
};

TEST_F(ReplayTrace, ReportsStatesEmcysAHeartbeatLossAndAJamAsTheDaemonSeesThem) {
  afsd::replay::Replayer r(config_);
  for (int i = 0; i < 100; ++i) {  // 1 s feeding at 100 rpm, heartbeats every 100 ms
    period(r, i * 0.01, 100.0, 100.0, 20.0);
    if (i % 10 == 0) r.feed(at(i * 0.01, afsd::canopen::encode_heartbeat(1, afsd::canopen::NmtState::kOperational)));
  }
  afsd::canopen::Emcy overload;
  overload.code = afsd::asda_a2::kOverloadCode;
  for (int i = 100; i < 150; ++i) period(r, i * 0.01, 100.0, 0.0, 250.0);  // jammed: stalled at 250 %
  r.feed(at(1.5, afsd::canopen::encode_emcy(1, overload)));
  for (int i = 150; i < 200; ++i) period(r, i * 0.01, 0.0, 0.0, 0.0, 0x0218);  // fault

  std::vector<std::string> kinds;
  const afsd::replay::ReplayEvent* jam = nullptr;
  const afsd::replay::ReplayEvent* lost = nullptr;
  for (const auto& e : r.events()) {
    kinds.push_back(e.source + " " + e.kind + " " + e.text);
    if (e.kind == "jam_detected" && jam == nullptr) jam = &e;
    if (e.kind == "heartbeat_lost") lost = &e;
  }
  auto has = [&](const std::string& text) {
    return std::any_of(kinds.begin(), kinds.end(),
                       [&](const std::string& k) { return k.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(has("screw state unknown -> operation enabled")) << ::testing::PrintToString(kinds);
  EXPECT_TRUE(has("screw nmt_state NMT unknown -> operational"));
  EXPECT_TRUE(has("screw emcy EMCY 0x3230 AL006"));
  EXPECT_TRUE(has("screw state operation enabled -> fault"));
  ASSERT_NE(jam, nullptr) << ::testing::PrintToString(kinds);
  EXPECT_NE(jam->text.find("torque above limit"), std::string::npos) << jam->text;
  // Torque above 80 % from 1.0 s, held for jam.torque_hold_ms (100 ms): declared at 1.1 s, one period late at most.
  const double jam_s = static_cast<double>(jam->time_unix_ns - 1'797'446'553'000'000'000) / 1e9;
  EXPECT_GE(jam_s, 1.1 - 1e-9);
  EXPECT_LE(jam_s, 1.12);
  ASSERT_NE(lost, nullptr);
  // The last heartbeat at 0.9 s, canopen.heartbeat_consumer_timeout_ms 250 later.
  EXPECT_EQ(lost->time_unix_ns - 1'797'446'553'000'000'000, 1'150'000'000);
  EXPECT_EQ(r.summary().syncs, 200u);
  EXPECT_EQ(r.summary().emcys, 1u);
}

// A recording the daemon wrote at a jam ends with its own answer to it: the screw's target 0, sent
// before the SYNC that the replay judges the last torque samples at. The replay judges them against
// the target in force when they were read, as the daemon did, not against that answer
// (Recorder.ForcedJamIsRecordedAndAfsdReplayFindsItInTheTrace missed its jam so now and then).
TEST_F(ReplayTrace, AJamIsFoundAlsoWhenTheTraceEndsWithTheDaemonsStopCommand) {
  afsd::replay::Replayer r(config_);
  for (int i = 0; i < 100; ++i) period(r, i * 0.01, 100.0, 100.0, 20.0);
  for (int i = 100; i < 111; ++i) period(r, i * 0.01, 100.0, 0.0, 250.0);  // stalled: 110 ms above the limit
  for (int i = 111; i < 114; ++i) period(r, i * 0.01, 0.0, 0.0, 250.0);    // the daemon's stop
  const auto jam = std::find_if(r.events().begin(), r.events().end(),
                                [](const afsd::replay::ReplayEvent& e) { return e.kind == "jam_detected"; });
  ASSERT_NE(jam, r.events().end());
  EXPECT_NE(jam->text.find("torque above limit"), std::string::npos) << jam->text;
  EXPECT_NE(jam->text.find("(cmd 100.0)"), std::string::npos) << jam->text;
}

TEST_F(ReplayTrace, NoJamWhileTheTorqueStaysBelowTheLimit) {
  afsd::replay::Replayer r(config_);
  for (int i = 0; i < 300; ++i) period(r, i * 0.01, 100.0, 100.0, 60.0);
  for (const auto& e : r.events()) EXPECT_NE(e.kind, "jam_detected") << e.text;
}

}  // namespace
