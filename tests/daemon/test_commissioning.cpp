// Commissioning commands as the daemon judges them (daemon/commands.hpp: apply_command, a pure
// function) and the table of SDO transfers waiting for the master (daemon/commissioning.hpp):
// what is refused and why, the bytes a write puts on the bus, and the reply each result gets.
#include <gtest/gtest.h>

#include <cstring>

#include "daemon/commissioning.hpp"
#include "daemon/loop_parameters.hpp"
#include "drivers/canopen/protocol.hpp"
#include "tests/support/config_files.hpp"

namespace afsd::daemon {
namespace {

using namespace std::chrono_literals;

class Commissioning : public test::ConfigFiles {
 protected:
  void SetUp() override {
    test::ConfigFiles::SetUp();
    parameters_ = make_loop_parameters(config::load_feeder_config(config()), 1);
    context_.running = true;
    context_.screw_node = 1;
    context_.traverse_node = 2;
    context_.drives_booted = true;
    context_.axes_standing = true;
  }
  dds::CommandSample sdo(dds::CommandKind kind, std::uint16_t node, std::uint16_t index, dds::SdoType type,
                         std::int64_t value = 0) const {
    dds::CommandSample c;
    c.command_id = 7;
    c.sender.set("test");
    c.kind = kind;
    c.node_id = node;
    c.sdo_index = index;
    c.sdo_sub = 0;
    c.sdo_type = type;
    c.sdo_value = value;
    return c;
  }
  CommandOutcome judge(const dds::CommandSample& c) { return apply_command(c, parameters_, context_, settings_); }

  LoopParameters parameters_;
  CommandContext context_;
  OperatorSettings settings_;
};

TEST_F(Commissioning, AReadOfADriveIsHandedToTheMaster) {
  const CommandOutcome out = judge(sdo(dds::CommandKind::kSdoRead, 1, 0x2101, dds::SdoType::kNone));
  ASSERT_TRUE(out.accepted) << out.reason.data;
  EXPECT_TRUE(out.sdo);
  EXPECT_TRUE(out.sdo_request.upload);
  EXPECT_EQ(out.sdo_request.node, 1);
  EXPECT_EQ(out.sdo_request.index, 0x2101);
}

TEST_F(Commissioning, ReadsAreAllowedWhileFeeding) {
  settings_.request.enabled = true;
  context_.axes_standing = false;
  EXPECT_TRUE(judge(sdo(dds::CommandKind::kSdoRead, 2, 0x6041, dds::SdoType::kU16)).accepted);
}

TEST_F(Commissioning, AWriteCarriesTheValuesBytesInTheTypesSize) {
  const CommandOutcome out = judge(sdo(dds::CommandKind::kSdoWrite, 2, 0x6083, dds::SdoType::kI16, -2));
  ASSERT_TRUE(out.accepted) << out.reason.data;
  EXPECT_FALSE(out.sdo_request.upload);
  EXPECT_EQ(out.sdo_request.size, 2);
  EXPECT_EQ(out.sdo_request.value & 0xFFFFu, 0xFFFEu);
}

TEST_F(Commissioning, WritesAndResetsAreRefusedWhileTheFeederIsEnabledOrAnAxisMoves) {
  settings_.request.enabled = true;
  for (const dds::CommandKind kind : {dds::CommandKind::kSdoWrite, dds::CommandKind::kNmtReset}) {
    const CommandOutcome out = judge(sdo(kind, 1, 0x6083, dds::SdoType::kU32, 500));
    EXPECT_FALSE(out.accepted);
    EXPECT_STREQ(out.field.data, "kind");
    EXPECT_NE(out.reason.view().find("the feeder is enabled: disable it (afsd-cmd disable)"), std::string::npos)
        << out.reason.data;
  }
  settings_.request.enabled = false;
  context_.axes_standing = false;
  const CommandOutcome moving = judge(sdo(dds::CommandKind::kSdoWrite, 1, 0x6083, dds::SdoType::kU32, 500));
  EXPECT_FALSE(moving.accepted);
  EXPECT_NE(moving.reason.view().find("an axis still moves"), std::string::npos) << moving.reason.data;
}

TEST_F(Commissioning, ANodeThatIsNoDriveOfThisDaemonIsRefusedNamingTheDrives) {
  const CommandOutcome out = judge(sdo(dds::CommandKind::kSdoRead, 5, 0x1000, dds::SdoType::kNone));
  EXPECT_FALSE(out.accepted);
  EXPECT_STREQ(out.field.data, "node_id");
  EXPECT_NE(out.reason.view().find("node 5 is not a drive of this daemon; allowed 1 (screw) or 2 (traverse)"),
            std::string::npos)
      << out.reason.data;
}

TEST_F(Commissioning, NothingGoesToADriveWhileTheMasterBootsIt) {
  context_.drives_booted = false;
  const CommandOutcome out = judge(sdo(dds::CommandKind::kSdoRead, 1, 0x1000, dds::SdoType::kNone));
  EXPECT_FALSE(out.accepted);
  EXPECT_NE(out.reason.view().find("booting"), std::string::npos) << out.reason.data;
}

TEST_F(Commissioning, ValuesOutsideTheTypeAndUnknownTypesAreRefusedWithTheRange) {
  const CommandOutcome big = judge(sdo(dds::CommandKind::kSdoWrite, 1, 0x6060, dds::SdoType::kU8, 256));
  EXPECT_STREQ(big.field.data, "sdo_value");
  EXPECT_NE(big.reason.view().find("256 is out of range for u8; allowed 0 <= value <= 255"), std::string::npos)
      << big.reason.data;
  const CommandOutcome low = judge(sdo(dds::CommandKind::kSdoWrite, 1, 0x6060, dds::SdoType::kI8, -129));
  EXPECT_NE(low.reason.view().find("allowed -128 <= value <= 127"), std::string::npos) << low.reason.data;
  const CommandOutcome untyped = judge(sdo(dds::CommandKind::kSdoWrite, 1, 0x6060, dds::SdoType::kNone, 1));
  EXPECT_STREQ(untyped.field.data, "sdo_type");
  dds::CommandSample newer = sdo(dds::CommandKind::kSdoRead, 1, 0x6060, dds::SdoType::kNone);
  newer.sdo_type = static_cast<dds::SdoType>(255);  // a peer built from newer IDL
  EXPECT_STREQ(judge(newer).field.data, "sdo_type");
  const CommandOutcome zero = judge(sdo(dds::CommandKind::kSdoRead, 1, 0, dds::SdoType::kNone));
  EXPECT_STREQ(zero.field.data, "sdo_index");
}

TEST_F(Commissioning, AResetOfADisabledDriveIsAccepted) {
  const CommandOutcome out = judge(sdo(dds::CommandKind::kNmtReset, 2, 0, dds::SdoType::kNone));
  ASSERT_TRUE(out.accepted) << out.reason.data;
  EXPECT_TRUE(out.nmt_reset);
  EXPECT_EQ(out.sdo_request.node, 2);
}

TEST(SdoTypes, DecodeSignExtendsTheSignedTypes) {
  EXPECT_EQ(dds::sdo_decode(dds::SdoType::kI8, 0xFF), -1);
  EXPECT_EQ(dds::sdo_decode(dds::SdoType::kI16, 0x8000), -32768);
  EXPECT_EQ(dds::sdo_decode(dds::SdoType::kU16, 0x12345678), 0x5678);
  EXPECT_EQ(dds::sdo_decode(dds::SdoType::kI32, 0xFFFFFFFE), -2);
  EXPECT_EQ(dds::sdo_decode(dds::SdoType::kNone, 0xFFFFFFFF), 0xFFFFFFFFLL);
  EXPECT_EQ(dds::sdo_max(dds::SdoType::kU32), 0xFFFFFFFFLL);
  EXPECT_EQ(dds::sdo_min(dds::SdoType::kI32), -2147483648LL);
}

PendingSdo pending(std::uint16_t node, dds::SdoType type, bool upload) {
  PendingSdo p;
  p.command.command_id = 42;
  p.command.sender.set("afsd-cmd@rig:1");
  p.command.kind = upload ? dds::CommandKind::kSdoRead : dds::CommandKind::kSdoWrite;
  p.command.sdo_type = type;
  p.request.node = node;
  p.request.index = 0x2101;
  p.request.upload = upload;
  return p;
}

TEST(PendingSdos, EachResultFindsItsTransferOnceAndLateOnesNone) {
  PendingSdos table;
  const auto t0 = canopen::TimePoint{} + 1s;
  const PendingSdo p = pending(1, dds::SdoType::kU16, true);
  const std::uint32_t a = table.add(p.command, p.request, t0 + 1s);
  const std::uint32_t b = table.add(p.command, p.request, t0 + 2s);
  EXPECT_NE(a, 0u);
  EXPECT_NE(a, b);
  for (std::size_t i = 2; i < PendingSdos::kSlots; ++i) EXPECT_NE(table.add(p.command, p.request, t0 + 2s), 0u);
  EXPECT_EQ(table.add(p.command, p.request, t0 + 2s), 0u) << "more transfers than slots";
  PendingSdo out;
  EXPECT_TRUE(table.take(a, out));
  EXPECT_FALSE(table.take(a, out)) << "taken twice";
  // The slot comes back with another tag: a's late result does not finish the new transfer.
  const std::uint32_t c = table.add(p.command, p.request, t0 + 1s);
  EXPECT_NE(c, a);
  EXPECT_FALSE(table.take(a, out));
  // Past its deadline a transfer is lost; before it, only its node's reboot loses it.
  EXPECT_FALSE(table.take_lost(t0, 0, out));
  EXPECT_TRUE(table.take_lost(t0 + 1s, 0, out));
  EXPECT_FALSE(table.take_lost(t0 + 1s, 0, out));
  EXPECT_TRUE(table.take_lost(t0, 1, out));
}

TEST(SdoReplies, AReadAnswersTheValueAsTheTypeReadsIt) {
  canopen::SdoResult r;
  r.upload = true;
  r.value = 0xFFFE;
  r.size = 2;
  const dds::CommandReplySample reply = sdo_reply(pending(1, dds::SdoType::kI16, true), r);
  EXPECT_TRUE(reply.accepted);
  EXPECT_EQ(reply.command_id, 42u);
  EXPECT_STREQ(reply.sender.data, "afsd-cmd@rig:1");
  EXPECT_EQ(reply.sdo_value, -2);
  EXPECT_EQ(reply.sdo_raw, 0xFFFEu);
  EXPECT_EQ(reply.sdo_size, 2u);
  EXPECT_EQ(reply.sdo_abort_code, 0u);
}

TEST(SdoReplies, AStringComesAsText) {
  const char name[] = "ASDA-A2 (simulated)";
  canopen::SdoResult r;
  r.upload = true;
  r.data = reinterpret_cast<const std::uint8_t*>(name);
  r.size = std::strlen(name);
  EXPECT_STREQ(sdo_reply(pending(1, dds::SdoType::kNone, true), r).sdo_text.data, name);
}

TEST(SdoReplies, AnAbortIsRefusedWithItsCodeAndCia301Text) {
  canopen::SdoResult r;
  r.abort_code = 0x06020000;
  const dds::CommandReplySample reply = sdo_reply(pending(2, dds::SdoType::kU16, false), r);
  EXPECT_FALSE(reply.accepted);
  EXPECT_STREQ(reply.field.data, "sdo");
  EXPECT_EQ(reply.sdo_abort_code, 0x06020000u);
  EXPECT_NE(reply.reason.view().find("node 2, object 0x2101:0: SDO abort 0x06020000: "), std::string::npos)
      << reply.reason.data;
  EXPECT_NE(reply.reason.view().find(canopen::sdo_abort_text(0x06020000)), std::string::npos) << reply.reason.data;
  const dds::CommandReplySample lost = sdo_lost_reply(pending(2, dds::SdoType::kU16, true), "the node is booted again");
  EXPECT_EQ(lost.sdo_abort_code, canopen::sdo_abort::kTimeout);
  EXPECT_NE(lost.reason.view().find("the node is booted again"), std::string::npos) << lost.reason.data;
}

}  // namespace
}  // namespace afsd::daemon
