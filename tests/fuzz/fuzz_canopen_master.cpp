// The CANopen master as the daemon runs it (two ASD-A2 drivers on one bus, master heartbeat on),
// fed a sequence of frames and timer events from the fuzzer's bytes: boot (boot-up, boot-script SDO
// writes and their read-backs), SDO transfers (expedited, segmented uploads, aborts, late answers),
// heartbeats, EMCY, and TPDOs decoded by the CiA 402 drivers. It looks for memory and UB errors
// and for state the master must never reach.
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/can/in_process_bus.hpp"
#include "drivers/canopen/master.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace afsd;
using namespace std::chrono_literals;

// Each record's operation byte (op % 8): 0-3 the frame arrives from a drive and the master polls;
// 4 time passes (data[0] + 1 ms) and it polls; 5 sync_and_write; 6 and 7 the owner queues an SDO
// upload or download (node 1 or 2 by data[0] bit 0, index data[1..2], sub data[3], value data[4..7]).
enum Op : std::uint8_t { kFrame = 3, kTime = 4, kSync = 5, kUpload = 6, kDownload = 7 };

canopen::MasterConfig master_config() {
  canopen::MasterConfig c;
  c.master_node_id = 127;
  return c;
}

asda_a2::Profile profile(double lead_mm_per_rev) {
  asda_a2::Profile p;
  p.gear_ratio = 10.0;
  p.lead_mm_per_rev = lead_mm_per_rev;
  p.quick_stop_on_lost_master = true;
  return p;
}

// The drive's state as the daemon reads it after every poll: each must stay a valid value.
void read_feedback(const asda_a2::AsdaA2Drive& d) {
  (void)d.actual_output_rpm();
  (void)d.actual_torque_percent();
  if (d.state() > ds402::State::kUnknown) std::abort();
  (void)d.alarm();
}

void run(const std::uint8_t* data, std::size_t size) {
  can::InProcessBus bus(can::InProcessBus::Options{2, 64});
  const auto master_end = bus.open();
  const auto drives_end = bus.open();
  canopen::Master master(*master_end, master_config());
  asda_a2::AsdaA2Drive screw(1, profile(0.0));
  asda_a2::AsdaA2Drive traverse(2, profile(5.0));
  master.add_driver(screw);
  master.add_driver(traverse);
  canopen::TimePoint now = canopen::TimePoint{} + 1h;
  master.boot(now);

  fuzz::FrameRecords records(data, size);
  can::Frame sent;
  for (fuzz::FrameRecord r; records.next(r);) {
    const canopen::NodeId node = (r.frame.data[0] & 1) ? 2 : 1;
    const auto index = static_cast<std::uint16_t>(r.frame.data[1] | r.frame.data[2] << 8);
    const std::uint32_t value = static_cast<std::uint32_t>(r.frame.data[4] | r.frame.data[5] << 8 |
                                                           r.frame.data[6] << 16 | r.frame.data[7] << 24);
    switch (r.op % 8) {
      case kTime:
        now += std::chrono::milliseconds(r.frame.data[0] + 1);
        master.poll(now);
        break;
      case kSync: master.sync_and_write(now); break;
      case kUpload: master.sdo_upload(node, index, r.frame.data[3], r.op); break;
      case kDownload:
        master.sdo_download(node, index, r.frame.data[3], value, static_cast<std::uint8_t>(1 + (r.op >> 3) % 4), r.op);
        break;
      default:
        drives_end->send(r.frame);
        master.poll(now);
        break;
    }
    while (drives_end->receive(sent)) {}
    read_feedback(screw);
    read_feedback(traverse);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // A drive booting as the master asks (boot-up, an answer to each boot-script write), then
  // reporting operational, a TPDO, an EMCY and a segmented upload of 0x1008.
  fuzz::write_seeds_if_asked([] {
    std::vector<std::uint8_t> boot;
    fuzz::append_record(boot, kFrame, canopen::encode_heartbeat(1, canopen::NmtState::kBootUp));
    asda_a2::AsdaA2Drive probe(1, profile(0.0));
    // The master's own writes (0x1017 producer time, 0x1016 consumer of its heartbeat), then the driver's.
    std::vector<canopen::SdoWrite> script{{0x1017, 0, 100, 2}, {0x1016, 1, 127u << 16 | 300u, 4, true}};
    for (const auto& w : probe.boot_script()) script.push_back(w);
    for (const auto& w : script) {
      fuzz::append_record(boot, kFrame, canopen::encode_sdo_download_response(1, w.index, w.sub));
      if (w.verify)
        fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload_expedited(1, w.index, w.sub, w.value, w.size));
    }
    fuzz::append_record(boot, kFrame, canopen::encode_heartbeat(1, canopen::NmtState::kOperational));
    can::Frame tpdo;
    const std::uint32_t values[2] = {0x0237, 1200};
    canopen::pack_pdo(asda_a2::pdo_layout(profile(0.0)).tpdos.at(0), values, tpdo, 1);
    fuzz::append_record(boot, kFrame, tpdo);
    fuzz::append_record(boot, kSync, can::Frame{});
    canopen::Emcy overload;
    overload.code = asda_a2::kOverloadCode;
    fuzz::append_record(boot, kFrame, canopen::encode_emcy(1, overload));
    can::Frame upload;
    upload.data = {0, 0x08, 0x10, 0, 0, 0, 0, 0};  // node 1, 0x1008 sub 0
    fuzz::append_record(boot, kUpload, upload);
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload_segmented(1, 0x1008, 0, 10));
    const std::uint8_t text[7] = {'A', 'S', 'D', 'A', '-', 'A', '2'};
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload_segment_response(1, false, text, 7, false));
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload_segment_response(1, true, text, 3, true));
    can::Frame later;
    later.data[0] = 200;
    fuzz::append_record(boot, kTime, later);
    return std::vector<fuzz::Seed>{{"boot-node-1", boot}};
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  run(data, size);
  return 0;
}
