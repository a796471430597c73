// Every CiA 301 frame decoder on arbitrary frames: NMT, SYNC, heartbeat, EMCY, SDO (client and
// server side, expedited and segmented), PDO unpacking with the ASD-A2 layout the master configures,
// and SocketCAN error frames. Besides memory and UB errors (ASan, UBSan) it checks what each decoder
// promises about what it accepts.
#include <cstdint>
#include <cstdlib>

#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/canopen/pdo.hpp"
#include "drivers/canopen/protocol.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace afsd;

void require(bool ok) {
  if (!ok) std::abort();
}

const ds402::Cia402Layout& layout() {
  static const ds402::Cia402Layout l = asda_a2::pdo_layout(asda_a2::Profile{});
  return l;
}

void decode_all(const can::Frame& f) {
  if (const auto nmt = canopen::decode_nmt(f)) {
    require(nmt->node <= canopen::kMaxNodeId);
    const can::Frame again = canopen::encode_nmt(nmt->command, nmt->node);
    require(again.id == f.id && again.len == f.len && again.data[0] == f.data[0] && again.data[1] == f.data[1]);
    (void)canopen::to_string(nmt->command);
  }
  (void)canopen::is_sync(f);
  if (const auto hb = canopen::decode_heartbeat(f)) {
    require(hb->node >= 1 && hb->node <= canopen::kMaxNodeId);
    (void)canopen::to_string(hb->state);
  }
  if (const auto emcy = canopen::decode_emcy(f)) {
    require(emcy->node >= 1 && emcy->node <= canopen::kMaxNodeId);
    require(canopen::encode_emcy(emcy->node, emcy->emcy).data == f.data);
    (void)canopen::emcy_class_text(emcy->emcy.code);
    (void)asda_a2::find_alarm(emcy->emcy.code);
  }
  const canopen::NodeId node = static_cast<canopen::NodeId>(f.id & 0x7F);
  for (const bool from_server : {false, true}) {
    if (const auto sdo = canopen::decode_sdo(f, node, from_server)) {
      require(sdo->size <= 7);
      if (sdo->command == canopen::SdoCommand::kUploadExpeditedResponse ||
          sdo->command == canopen::SdoCommand::kDownloadRequest) {
        require(sdo->size <= 4);
      }
      if (sdo->command == canopen::SdoCommand::kAbort) (void)canopen::sdo_abort_text(sdo->value);
    }
  }
  for (const auto& m : layout().tpdos) {
    std::uint32_t values[8] = {};
    if (canopen::unpack_pdo(m, f, values)) require(f.len >= m.byte_length());
  }
  // An error frame carries its class in the identifier (linux/can/error.h).
  for (const auto state : {can::BusState::kErrorActive, can::BusState::kErrorPassive, can::BusState::kBusOff}) {
    const can::BusState next = can::apply_error_frame(state, f.id, f.data);
    require(next <= can::BusState::kDown);
    (void)can::to_string(next);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::write_seeds_if_asked([] {
    std::vector<fuzz::Seed> seeds;
    std::vector<std::uint8_t> all;
    const std::uint8_t seg[7] = {'A', 'S', 'D', 'A', '-', 'A', '2'};
    canopen::Emcy overload;
    overload.code = asda_a2::kOverloadCode;
    overload.error_register = 0x01;
    const can::Frame frames[] = {
        canopen::encode_nmt(canopen::NmtCommand::kResetCommunication, 1),
        canopen::encode_sync(),
        canopen::encode_heartbeat(1, canopen::NmtState::kOperational),
        canopen::encode_emcy(2, overload),
        canopen::encode_sdo_download(1, 0x1017, 0, 100, 2),
        canopen::encode_sdo_upload(1, 0x1008, 0),
        canopen::encode_sdo_upload_segment(1, true),
        canopen::encode_sdo_download_response(1, 0x1017, 0),
        canopen::encode_sdo_upload_expedited(1, 0x6041, 0, 0x0237, 2),
        canopen::encode_sdo_upload_segmented(1, 0x1008, 0, 19),
        canopen::encode_sdo_upload_segment_response(1, false, seg, 7, false),
        canopen::encode_sdo_abort(2, false, 0x6060, 0, canopen::sdo_abort::kNoObject),
    };
    for (const auto& f : frames) fuzz::append_record(all, 0, f);
    can::Frame tpdo1;
    const std::uint32_t values[2] = {0x0237, 1200};
    canopen::pack_pdo(layout().tpdos.at(0), values, tpdo1, 1);
    fuzz::append_record(all, 0, tpdo1);
    seeds.push_back({"all-kinds", all});
    return seeds;
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::FrameRecords records(data, size);
  for (fuzz::FrameRecord r; records.next(r);) decode_all(r.frame);
  return 0;
}
