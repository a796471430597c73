// Byte-exact codec tests: every frame the stack builds or parses, checked against CiA 301/402 bytes.
#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <cstring>

#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/can/socketcan_bus.hpp"
#include "drivers/canopen/pdo.hpp"
#include "drivers/canopen/protocol.hpp"
#include "drivers/ds402/cia402.hpp"

using namespace afsd;
using namespace afsd::canopen;

namespace {
void expect_frame(const can::Frame& f, std::uint32_t id, std::initializer_list<int> bytes) {
  EXPECT_EQ(f.id, id);
  ASSERT_EQ(f.len, bytes.size());
  int i = 0;
  for (int b : bytes) EXPECT_EQ(f.data[i++], b) << "byte " << i - 1 << " of 0x" << std::hex << id;
}
can::Frame make(std::uint32_t id, std::initializer_list<int> bytes) {
  can::Frame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  int i = 0;
  for (int b : bytes) f.data[i++] = static_cast<std::uint8_t>(b);
  return f;
}
}  // namespace

TEST(Nmt, EncodesCommandAndNode) {
  expect_frame(encode_nmt(NmtCommand::kStart, 1), 0x000, {0x01, 0x01});
  expect_frame(encode_nmt(NmtCommand::kStop, 2), 0x000, {0x02, 0x02});
  expect_frame(encode_nmt(NmtCommand::kEnterPreOperational, 0), 0x000, {0x80, 0x00});
  expect_frame(encode_nmt(NmtCommand::kResetNode, 127), 0x000, {0x81, 0x7F});
  expect_frame(encode_nmt(NmtCommand::kResetCommunication, 5), 0x000, {0x82, 0x05});
}

TEST(Nmt, DecodesAndRejects) {
  const auto r = decode_nmt(make(0x000, {0x82, 0x02}));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->command, NmtCommand::kResetCommunication);
  EXPECT_EQ(r->node, 2);
  EXPECT_FALSE(decode_nmt(make(0x000, {0x03, 0x02})));  // no such command
  EXPECT_FALSE(decode_nmt(make(0x000, {0x01})));        // short
  EXPECT_FALSE(decode_nmt(make(0x000, {0x01, 0x80})));  // node 128
}

TEST(Sync, IsAnEmptyFrameOn0x080) {
  expect_frame(encode_sync(), 0x080, {});
  EXPECT_TRUE(is_sync(encode_sync()));
  EXPECT_FALSE(is_sync(make(0x080, {0x01})));
}

TEST(Heartbeat, EncodesEveryState) {
  expect_frame(encode_heartbeat(1, NmtState::kBootUp), 0x701, {0x00});
  expect_frame(encode_heartbeat(2, NmtState::kStopped), 0x702, {0x04});
  expect_frame(encode_heartbeat(3, NmtState::kOperational), 0x703, {0x05});
  expect_frame(encode_heartbeat(127, NmtState::kPreOperational), 0x77F, {0x7F});
}

TEST(Heartbeat, DecodesMasksToggleAndRejectsUnknownStates) {
  const auto hb = decode_heartbeat(make(0x705, {0x85}));  // toggle bit set (node guarding reply)
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->node, 5);
  EXPECT_EQ(hb->state, NmtState::kOperational);
  EXPECT_FALSE(decode_heartbeat(make(0x705, {0x06})));
  EXPECT_FALSE(decode_heartbeat(make(0x700, {0x05})));  // node 0
  EXPECT_FALSE(decode_heartbeat(make(0x705, {0x05, 0x00})));
}

TEST(Emcy, RoundTripsByteExact) {
  Emcy e;
  e.code = 0x3230;
  e.error_register = 0x01;
  e.manufacturer = {0x06, 0x00, 0xAA, 0xBB, 0xCC};
  const can::Frame f = encode_emcy(1, e);
  expect_frame(f, 0x081, {0x30, 0x32, 0x01, 0x06, 0x00, 0xAA, 0xBB, 0xCC});
  const auto m = decode_emcy(f);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->node, 1);
  EXPECT_EQ(m->emcy.code, 0x3230);
  EXPECT_EQ(m->emcy.error_register, 0x01);
  EXPECT_EQ(m->emcy.manufacturer[4], 0xCC);
  EXPECT_FALSE(decode_emcy(make(0x080, {})));  // that is SYNC
  EXPECT_FALSE(decode_emcy(make(0x081, {0x30, 0x32})));
}

TEST(Emcy, ClassTexts) {
  EXPECT_STREQ(emcy_class_text(0x0000), "error reset or no error");
  EXPECT_STREQ(emcy_class_text(0x3230), "voltage");
  EXPECT_STREQ(emcy_class_text(0x2310), "current");
  EXPECT_STREQ(emcy_class_text(0x8130), "communication: life guard or heartbeat error");
  EXPECT_STREQ(emcy_class_text(0x8611), "monitoring");
}

TEST(Emcy, WellFormedByCia301ErrorRegisterAndCodeClass) {
  EXPECT_TRUE(emcy_well_formed({0x3230, 0x01, {}}));   // AL006, generic error
  EXPECT_TRUE(emcy_well_formed({0x8130, 0x11, {}}));   // heartbeat error, generic + communication
  EXPECT_TRUE(emcy_well_formed({0x0000, 0x00, {}}));   // error reset
  EXPECT_TRUE(emcy_well_formed({0x0000, 0x01, {}}));   // a reset while another error remains
  EXPECT_TRUE(emcy_well_formed({0xFF01, 0x81, {}}));   // device specific
  EXPECT_TRUE(emcy_well_formed({0xF001, 0x01, {}}));   // additional functions
  EXPECT_FALSE(emcy_well_formed({0x3230, 0x00, {}}));  // an error without the generic error bit
  EXPECT_FALSE(emcy_well_formed({0x3230, 0x41, {}}));  // reserved bit 6 set
  EXPECT_FALSE(emcy_well_formed({0x0000, 0x40, {}}));
  EXPECT_FALSE(emcy_well_formed({0x0123, 0x01, {}}));  // no class 0x0xxx besides 0x0000
  EXPECT_FALSE(emcy_well_formed({0xA000, 0x01, {}}));  // 0xA000..0xEFFF: undefined
  EXPECT_FALSE(emcy_well_formed({0xEFFF, 0x01, {}}));
  EXPECT_FALSE(emcy_well_formed({0xF500, 0x01, {}}));  // 0xF100..0xFEFF: undefined
}

TEST(Emcy, CodesTheAsdaA2Sends) {
  EXPECT_TRUE(asda_a2::sends_emcy_code(0x0000));
  EXPECT_TRUE(asda_a2::sends_emcy_code(0x3230));  // in the alarm table
  EXPECT_TRUE(asda_a2::sends_emcy_code(0x8130));
  EXPECT_TRUE(asda_a2::sends_emcy_code(0x8210));   // CiA 301 protocol error: PDO length
  EXPECT_FALSE(asda_a2::sends_emcy_code(0x4210));  // a CiA 301 class, but not a code of this drive
  EXPECT_FALSE(asda_a2::sends_emcy_code(0x1000));
}

TEST(Sdo, ExpeditedDownloadCommandBytesBySize) {
  expect_frame(encode_sdo_download(1, 0x6060, 0x00, 0x03, 1), 0x601, {0x2F, 0x60, 0x60, 0x00, 0x03, 0, 0, 0});
  expect_frame(encode_sdo_download(1, 0x1017, 0x00, 100, 2), 0x601, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0});
  expect_frame(encode_sdo_download(2, 0x2000, 0x01, 0x123456, 3), 0x602, {0x27, 0x00, 0x20, 0x01, 0x56, 0x34, 0x12, 0});
  expect_frame(encode_sdo_download(2, 0x1400, 0x01, 0x80000202, 4), 0x602,
               {0x23, 0x00, 0x14, 0x01, 0x02, 0x02, 0x00, 0x80});
}

TEST(Sdo, ServerDecodesDownloadRequests) {
  const auto m = decode_sdo(make(0x601, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0xEE, 0xEE}), 1, false);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, SdoCommand::kDownloadRequest);
  EXPECT_EQ(m->index, 0x1017);
  EXPECT_EQ(m->size, 2);
  EXPECT_EQ(m->value & 0xFFFF, 100u);
  EXPECT_FALSE(decode_sdo(make(0x601, {0x21, 0x17, 0x10, 0x00, 0x64, 0, 0, 0}), 1, false));  // segmented: unsupported
  EXPECT_FALSE(decode_sdo(make(0x602, {0x2B, 0x17, 0x10, 0x00, 0x64, 0, 0, 0}), 1, false));  // other node
}

TEST(Sdo, UploadRequestAndExpeditedResponses) {
  expect_frame(encode_sdo_upload(1, 0x6041, 0x00), 0x601, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0});
  expect_frame(encode_sdo_upload_expedited(1, 0x6041, 0, 0x0237, 2), 0x581, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0});
  expect_frame(encode_sdo_upload_expedited(1, 0x6061, 0, 0x03, 1), 0x581, {0x4F, 0x61, 0x60, 0x00, 0x03, 0, 0, 0});
  expect_frame(encode_sdo_upload_expedited(1, 0x2300, 0, 0x000102, 3), 0x581,
               {0x47, 0x00, 0x23, 0x00, 0x02, 0x01, 0x00, 0});
  expect_frame(encode_sdo_upload_expedited(1, 0x1000, 0, 0x00020192, 4), 0x581,
               {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00});
  const auto m = decode_sdo(make(0x581, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0}), 1, true);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, SdoCommand::kUploadExpeditedResponse);
  EXPECT_EQ(m->size, 2);
  EXPECT_EQ(m->value, 0x0237u);
  const auto unsized = decode_sdo(make(0x581, {0x42, 0x41, 0x60, 0x00, 1, 2, 3, 4}), 1, true);
  ASSERT_TRUE(unsized);
  EXPECT_EQ(unsized->size, 0);
  EXPECT_EQ(decode_sdo(make(0x581, {0x60, 0x17, 0x10, 0, 0, 0, 0, 0}), 1, true)->command,
            SdoCommand::kDownloadResponse);
}

TEST(Sdo, SegmentedUpload) {
  expect_frame(encode_sdo_upload_segmented(1, 0x1008, 0, 19), 0x581, {0x41, 0x08, 0x10, 0x00, 19, 0, 0, 0});
  expect_frame(encode_sdo_upload_segment(1, false), 0x601, {0x60, 0, 0, 0, 0, 0, 0, 0});
  expect_frame(encode_sdo_upload_segment(1, true), 0x601, {0x70, 0, 0, 0, 0, 0, 0, 0});
  const std::uint8_t text[7] = {'A', 'S', 'D', 'A', '-', 'A', '2'};
  expect_frame(encode_sdo_upload_segment_response(1, false, text, 7, false), 0x581,
               {0x00, 'A', 'S', 'D', 'A', '-', 'A', '2'});
  // 3 bytes, last, toggle 1: 0x10 | (7-3) << 1 | 1 = 0x19.
  expect_frame(encode_sdo_upload_segment_response(1, true, text, 3, true), 0x581, {0x19, 'A', 'S', 'D', 0, 0, 0, 0});
  const auto seg = decode_sdo(make(0x581, {0x19, 'A', 'S', 'D', 0, 0, 0, 0}), 1, true);
  ASSERT_TRUE(seg);
  EXPECT_EQ(seg->command, SdoCommand::kUploadSegmentResponse);
  EXPECT_TRUE(seg->toggle);
  EXPECT_TRUE(seg->last);
  EXPECT_EQ(seg->size, 3);
  const auto init = decode_sdo(make(0x581, {0x41, 0x08, 0x10, 0x00, 19, 0, 0, 0}), 1, true);
  ASSERT_TRUE(init);
  EXPECT_EQ(init->command, SdoCommand::kUploadSegmentedResponse);
  EXPECT_TRUE(init->size_indicated);
  EXPECT_EQ(init->value, 19u);
  const auto req = decode_sdo(make(0x601, {0x70, 0, 0, 0, 0, 0, 0, 0}), 1, false);
  ASSERT_TRUE(req);
  EXPECT_EQ(req->command, SdoCommand::kUploadSegmentRequest);
  EXPECT_TRUE(req->toggle);
}

TEST(Sdo, AbortBothDirectionsAndTexts) {
  expect_frame(encode_sdo_abort(1, false, 0x6041, 0, sdo_abort::kReadOnly), 0x581,
               {0x80, 0x41, 0x60, 0x00, 0x02, 0x00, 0x01, 0x06});
  expect_frame(encode_sdo_abort(2, true, 0x1017, 0, sdo_abort::kTimeout), 0x602,
               {0x80, 0x17, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05});
  const auto m = decode_sdo(make(0x581, {0x80, 0x00, 0x30, 0x00, 0x00, 0x00, 0x02, 0x06}), 1, true);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, SdoCommand::kAbort);
  EXPECT_EQ(m->value, 0x06020000u);
  EXPECT_STREQ(sdo_abort_text(0x06020000), "object does not exist in the object dictionary");
  EXPECT_STREQ(sdo_abort_text(0x05040000), "SDO protocol timed out");
  EXPECT_STREQ(sdo_abort_text(0x06010002), "attempt to write a read only object");
  EXPECT_STREQ(sdo_abort_text(0x12345678), "unknown abort code");
  // Every CiA 301 code has its own text.
  for (std::uint32_t code :
       {0x05030000u, 0x05040001u, 0x05040002u, 0x05040003u, 0x05040004u, 0x05040005u, 0x06010000u,
        0x06010001u, 0x06040041u, 0x06040042u, 0x06040043u, 0x06040047u, 0x06060000u, 0x06070010u,
        0x06070012u, 0x06070013u, 0x06090011u, 0x06090030u, 0x06090031u, 0x06090032u, 0x06090036u,
        0x060A0023u, 0x08000000u, 0x08000020u, 0x08000021u, 0x08000022u, 0x08000023u, 0x08000024u}) {
    EXPECT_STRNE(sdo_abort_text(code), "unknown abort code") << std::hex << code;
  }
}

TEST(Pdo, ConfigurationWritesInCiA301Order) {
  PdoMapping m{PdoDirection::kReceive, 1, kSyncEveryCycle, {}, 0, true};
  ASSERT_TRUE(m.add(0x6040, 0, 16));
  ASSERT_TRUE(m.add(0x60FF, 0, 32));
  std::vector<SdoWrite> w;
  append_pdo_configuration(1, m, w);
  ASSERT_EQ(w.size(), 7u);
  EXPECT_EQ(w[0].index, 0x1400);
  EXPECT_EQ(w[0].sub, 1);
  EXPECT_EQ(w[0].value, 0x80000201u);  // disabled first
  EXPECT_EQ(w[1].index, 0x1600);
  EXPECT_EQ(w[1].value, 0u);  // then cleared
  EXPECT_EQ(w[2].value, 0x60400010u);
  EXPECT_EQ(w[3].value, 0x60FF0020u);
  EXPECT_EQ(w[4].index, 0x1600);
  EXPECT_EQ(w[4].value, 2u);  // count
  EXPECT_EQ(w[5].index, 0x1400);
  EXPECT_EQ(w[5].sub, 2);
  EXPECT_EQ(w[5].value, 1u);  // synchronous every SYNC
  EXPECT_EQ(w[6].index, 0x1400);
  EXPECT_EQ(w[6].value, 0x201u);  // enabled last
}

TEST(Pdo, DisabledPdoIsOnlyInvalidated) {
  PdoMapping m{PdoDirection::kTransmit, 3, kSyncEveryCycle, {}, 0, false};
  std::vector<SdoWrite> w;
  append_pdo_configuration(2, m, w);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].index, 0x1802);
  EXPECT_EQ(w[0].value, 0x80000382u);
}

TEST(Pdo, PackAndUnpackLittleEndian) {
  PdoMapping m{PdoDirection::kTransmit, 2, kSyncEveryCycle, {}, 0, true};
  m.add(0x6077, 0, 16);
  m.add(0x603F, 0, 16);
  m.add(0x6061, 0, 8);
  EXPECT_FALSE(m.add(0x606C, 0, 32));  // 5 + 4 bytes > 8
  const std::uint32_t values[3] = {static_cast<std::uint16_t>(-125), 0x3230, 3};
  can::Frame f;
  pack_pdo(m, values, f, 1);
  expect_frame(f, 0x281, {0x83, 0xFF, 0x30, 0x32, 0x03});
  std::uint32_t out[3] = {};
  ASSERT_TRUE(unpack_pdo(m, f, out));
  EXPECT_EQ(static_cast<std::int16_t>(out[0]), -125);
  EXPECT_EQ(out[1], 0x3230u);
  f.len = 4;
  EXPECT_FALSE(unpack_pdo(m, f, out));  // short PDOs are not processed
  f.len = 6;
  EXPECT_FALSE(unpack_pdo(m, f, out));  // nor longer ones: a frame of another length is not this PDO
}

TEST(CanErrorFrames, DecodeToBusStates) {
  std::array<std::uint8_t, 8> d{};
  EXPECT_EQ(can::apply_error_frame(can::BusState::kErrorActive, CAN_ERR_BUSOFF, d), can::BusState::kBusOff);
  EXPECT_EQ(can::apply_error_frame(can::BusState::kBusOff, CAN_ERR_RESTARTED, d), can::BusState::kErrorActive);
  d[1] = CAN_ERR_CRTL_TX_PASSIVE;
  EXPECT_EQ(can::apply_error_frame(can::BusState::kErrorActive, CAN_ERR_CRTL, d), can::BusState::kErrorPassive);
  d[1] = CAN_ERR_CRTL_RX_WARNING;
  EXPECT_EQ(can::apply_error_frame(can::BusState::kErrorActive, CAN_ERR_CRTL, d), can::BusState::kErrorWarning);
  d[1] = CAN_ERR_CRTL_ACTIVE;
  EXPECT_EQ(can::apply_error_frame(can::BusState::kErrorPassive, CAN_ERR_CRTL, d), can::BusState::kErrorActive);
  d[1] = 0;
  EXPECT_EQ(can::apply_error_frame(can::BusState::kErrorWarning, CAN_ERR_PROT, d), can::BusState::kErrorWarning);
}

TEST(Statusword, DecodesEveryStateByMask) {
  using ds402::State;
  EXPECT_EQ(ds402::decode_statusword(0x0000), State::kNotReadyToSwitchOn);
  EXPECT_EQ(ds402::decode_statusword(0x0250), State::kSwitchOnDisabled);  // with remote and voltage bits
  EXPECT_EQ(ds402::decode_statusword(0x0221), State::kReadyToSwitchOn);
  EXPECT_EQ(ds402::decode_statusword(0x0233), State::kSwitchedOn);
  EXPECT_EQ(ds402::decode_statusword(0x0637), State::kOperationEnabled);  // target reached set
  EXPECT_EQ(ds402::decode_statusword(0x0217), State::kQuickStopActive);
  EXPECT_EQ(ds402::decode_statusword(0x021F), State::kFaultReactionActive);
  EXPECT_EQ(ds402::decode_statusword(0x0208), State::kFault);
  EXPECT_EQ(ds402::decode_statusword(0x0001), State::kUnknown);
  for (State s : {State::kNotReadyToSwitchOn, State::kSwitchOnDisabled, State::kReadyToSwitchOn, State::kSwitchedOn,
                  State::kOperationEnabled, State::kQuickStopActive, State::kFaultReactionActive, State::kFault}) {
    EXPECT_EQ(ds402::decode_statusword(ds402::statusword::bits_of(s)), s) << ds402::to_string(s);
  }
}

TEST(Cia402Stepper, WalksFromSwitchOnDisabledToOperationEnabled) {
  using ds402::State;
  ds402::Stepper st;
  st.request(ds402::Target::kOperationEnabled);
  EXPECT_EQ(st.controlword(State::kSwitchOnDisabled), 0x06);
  EXPECT_EQ(st.controlword(State::kReadyToSwitchOn), 0x07);
  EXPECT_EQ(st.controlword(State::kSwitchedOn), 0x0F);
  EXPECT_EQ(st.controlword(State::kOperationEnabled), 0x0F);
  st.request(ds402::Target::kQuickStop);
  EXPECT_EQ(st.controlword(State::kOperationEnabled), 0x02);
  EXPECT_EQ(st.controlword(State::kQuickStopActive), 0x02);
  st.request(ds402::Target::kSwitchOnDisabled);
  EXPECT_EQ(st.controlword(State::kQuickStopActive), 0x00);
}

TEST(Cia402Stepper, FaultResetIsARisingEdgeOfBit7) {
  using ds402::State;
  ds402::Stepper st;
  st.request(ds402::Target::kOperationEnabled);
  EXPECT_EQ(st.controlword(State::kFault), 0x00);  // no reset asked: stay in fault
  st.request_fault_reset();
  EXPECT_EQ(st.controlword(State::kFault), 0x00);  // low first
  EXPECT_EQ(st.controlword(State::kFault), 0x80);  // then high
  EXPECT_EQ(st.controlword(State::kFault), 0x80);  // held until the drive leaves fault
  EXPECT_EQ(st.controlword(State::kSwitchOnDisabled), 0x06);
  EXPECT_FALSE(st.fault_reset_pending());
}

// The jam supervisor asks for the reset every cycle while the drive is in Fault: the edge must
// still rise (it restarted at "low" each time, and the drive never saw bit 7 high).
TEST(Cia402Stepper, AFaultResetAskedEveryCycleStillRises) {
  using ds402::State;
  ds402::Stepper st;
  st.request(ds402::Target::kOperationEnabled);
  st.request_fault_reset();
  EXPECT_EQ(st.controlword(State::kFault), 0x00);
  st.request_fault_reset();
  EXPECT_EQ(st.controlword(State::kFault), 0x80);  // the edge
  st.request_fault_reset();                        // still in Fault: another edge
  EXPECT_EQ(st.controlword(State::kFault), 0x00);
  st.request_fault_reset();
  EXPECT_EQ(st.controlword(State::kFault), 0x80);
  st.request_fault_reset();
  EXPECT_EQ(st.controlword(State::kSwitchOnDisabled), 0x06);  // out of Fault: on to the target
  EXPECT_FALSE(st.fault_reset_pending());
}

TEST(Cia402Slave, TransitionsFollowTheControlword) {
  using ds402::State;
  EXPECT_EQ(ds402::slave_transition(State::kSwitchOnDisabled, 0, 0x06, true), State::kReadyToSwitchOn);
  EXPECT_EQ(ds402::slave_transition(State::kReadyToSwitchOn, 0x06, 0x07, true), State::kSwitchedOn);
  EXPECT_EQ(ds402::slave_transition(State::kSwitchedOn, 0x07, 0x0F, true), State::kOperationEnabled);
  EXPECT_EQ(ds402::slave_transition(State::kOperationEnabled, 0x0F, 0x02, true), State::kQuickStopActive);
  EXPECT_EQ(ds402::slave_transition(State::kOperationEnabled, 0x0F, 0x07, true), State::kSwitchedOn);
  EXPECT_EQ(ds402::slave_transition(State::kOperationEnabled, 0x0F, 0x00, true), State::kSwitchOnDisabled);
  EXPECT_EQ(ds402::slave_transition(State::kFault, 0x80, 0x80, true), State::kFault);   // no edge
  EXPECT_EQ(ds402::slave_transition(State::kFault, 0x00, 0x80, false), State::kFault);  // cause not gone
  EXPECT_EQ(ds402::slave_transition(State::kFault, 0x00, 0x80, true), State::kSwitchOnDisabled);
  EXPECT_EQ(ds402::slave_transition(State::kSwitchOnDisabled, 0x00, 0x0F, true), State::kSwitchOnDisabled);
}

TEST(AsdaA2, ParameterObjects) {
  EXPECT_EQ(asda_a2::parameter_index(3, 0), 0x2300);
  EXPECT_EQ(asda_a2::parameter_index(1, 1), 0x2101);
  EXPECT_EQ(asda_a2::parameter_index(3, 1), 0x2301);
  EXPECT_EQ(asda_a2::parameter_index(2, 10), 0x220A);
  EXPECT_EQ(asda_a2::baud_code(1000), 4);
  EXPECT_EQ(asda_a2::baud_code(125), 0);
  EXPECT_EQ(asda_a2::baud_code(800), -1);
}

// Delta's notation: the parameter number is decimal, written into the index in hex (Delta: P1-45 is
// 0x212D); sub-index 0. Anything else starting with P is refused naming the allowed range.
TEST(AsdaA2, ParameterNotationIsItsObject) {
  EXPECT_EQ(asda_a2::parse_parameter("P1-01").index, 0x2101);
  EXPECT_EQ(asda_a2::parse_parameter("P1-45").index, 0x212D);
  EXPECT_EQ(asda_a2::parse_parameter("p3-0").index, 0x2300);
  EXPECT_EQ(asda_a2::parse_parameter("P7-99").index, 0x2763);
  EXPECT_FALSE(asda_a2::parse_parameter("0x6060").index.has_value());
  EXPECT_TRUE(asda_a2::parse_parameter("0x6060").error.empty());
  for (const char* bad : {"P8-01", "P1-100", "P1", "P1-", "P-01", "P1-0x1", "Px-01"}) {
    const asda_a2::ParameterParse p = asda_a2::parse_parameter(bad);
    EXPECT_FALSE(p.index.has_value()) << bad;
    EXPECT_NE(p.error.find("allowed Px-yy with group x 0 .. 7 and number yy 00 .. 99"), std::string::npos) << p.error;
  }
}

TEST(AsdaA2, UnitConversionsThroughGearAndLead) {
  asda_a2::Profile p;
  p.gear_ratio = 10.0;
  p.lead_mm_per_rev = 5.0;
  EXPECT_EQ(asda_a2::output_rpm_to_units(p, 60.0), 6000);  // 600 motor rpm in 0.1 rpm
  EXPECT_DOUBLE_EQ(asda_a2::units_to_output_rpm(p, 6000), 60.0);
  EXPECT_DOUBLE_EQ(asda_a2::output_rpm_to_mm_s(p, 60.0), 5.0);  // one output rev per second
  EXPECT_DOUBLE_EQ(asda_a2::mm_s_to_output_rpm(p, 10.0), 120.0);
  EXPECT_DOUBLE_EQ(asda_a2::units_to_torque_percent(p, -1234), -123.4);
}

TEST(AsdaA2, AlarmTableHasTheJamSignature) {
  const auto* al006 = asda_a2::find_alarm(0x3230);
  ASSERT_NE(al006, nullptr);
  EXPECT_STREQ(al006->id, "AL006");
  EXPECT_STREQ(al006->name, "overload");
  EXPECT_TRUE(al006->jam_signature);
  ASSERT_NE(asda_a2::find_alarm(0x3231), nullptr);
  EXPECT_TRUE(asda_a2::find_alarm(0x3231)->jam_signature);
  EXPECT_STREQ(asda_a2::find_alarm(0x8130)->id, "AL180");
  EXPECT_FALSE(asda_a2::find_alarm(0x8611)->jam_signature);
  EXPECT_EQ(asda_a2::find_alarm(0x1234), nullptr);
}

TEST(AsdaA2, PdoLayoutBootScript) {
  asda_a2::AsdaA2Drive drive(1, asda_a2::Profile{});
  const auto script = drive.boot_script();
  // RPDO1 (7 writes) + RPDO2..4 (1 each) + TPDO1 (7) + TPDO2 (8) + TPDO3..4 (1 each) + 0x6060 + 0x6083 + 0x6084.
  ASSERT_EQ(script.size(), 7u + 3u + 7u + 8u + 2u + 3u);
  EXPECT_EQ(script[0].value, 0x80000201u);
  EXPECT_EQ(script[26].index, 0x1803);
  EXPECT_EQ(script[26].value, 0x80000481u);
  EXPECT_EQ(script[27].index, 0x6060);
  EXPECT_EQ(script[27].value, 3u);
  EXPECT_EQ(script[27].size, 1);
}

TEST(AsdaA2, QuickStopOnLostMasterIsAVerifiedBootWrite) {
  asda_a2::Profile p;
  p.quick_stop_on_lost_master = true;
  asda_a2::AsdaA2Drive drive(1, p);
  const auto script = drive.boot_script();
  ASSERT_EQ(script.size(), 7u + 3u + 7u + 8u + 2u + 3u + 1u);
  EXPECT_EQ(script.back().index, 0x6007);
  EXPECT_EQ(script.back().value, 3u);  // CiA 402 abort connection option: quick stop
  EXPECT_EQ(script.back().size, 2);
  EXPECT_TRUE(script.back().verify);
  EXPECT_FALSE(script[27].verify);
}

// On a kernel without AF_CAN (this project's CI host) the error says so and points to the UML
// recipe; on one with it, a missing interface is named. Either way the message says what to do.
TEST(SocketCan, OpeningFailsWithAnActionableMessage) {
  try {
    can::SocketCanBus bus({"afsdnosuch0"});
    ADD_FAILURE() << "opened a CAN interface that does not exist";
  } catch (const can::CanError& e) {
    const std::string what = e.what();
    const bool no_kernel_can = what.find("this kernel has no SocketCAN") != std::string::npos &&
                               what.find("scripts/uml-run.sh") != std::string::npos;
    const bool no_interface = what.find("no such CAN interface 'afsdnosuch0'") != std::string::npos;
    EXPECT_TRUE(no_kernel_can || no_interface) << what;
  }
}
