// The simulated ASD-A2 (drivers/sim, what afsd-sim-drive and the daemon's sim mode run) fed frames
// from a master: its decoders of NMT, SYNC, SDO requests (expedited downloads, uploads, segmented
// uploads, aborts), RPDOs and the master's heartbeat, and the object dictionary and CiA 402 state
// machine behind them. It looks for memory and UB errors and for values the drive must never report.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "drivers/can/in_process_bus.hpp"
#include "drivers/canopen/protocol.hpp"
#include "drivers/sim/sim_drive.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using namespace afsd;
using namespace std::chrono_literals;

// Each record's operation byte (op % 4): 0-2 the frame arrives from the master and the drive
// steps; 3 time passes (data[0] + 1 ms) and the drive steps.
enum Op : std::uint8_t { kFrame = 0, kTime = 3 };

void run(const std::uint8_t* data, std::size_t size) {
  can::InProcessBus bus(can::InProcessBus::Options{2, 64});
  const auto drive_end = bus.open();
  const auto master_end = bus.open();
  sim::SimDriveConfig config;
  config.node_id = 1;
  config.boot_delay = 1ms;
  sim::FrictionLoad load(20.0);
  sim::SimDrive drive(*drive_end, config, load);
  sim::TimePoint now = sim::TimePoint{} + 1h;
  drive.step(now);

  fuzz::FrameRecords records(data, size);
  can::Frame answer;
  for (fuzz::FrameRecord r; records.next(r);) {
    if (r.op % 4 == kTime) {
      now += std::chrono::milliseconds(r.frame.data[0] + 1);
    } else {
      master_end->send(r.frame);
    }
    drive.step(now);
    while (master_end->receive(answer)) {}
    if (!std::isfinite(drive.motor_rpm()) || !std::isfinite(drive.torque_percent()) ||
        std::abs(drive.torque_percent()) > config.torque_limit_percent + 1e-9) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // A master booting the drive: reset, boot script writes, start, heartbeat, SYNC with an RPDO
  // (controlword and target velocity), an upload of 0x1008 in segments.
  fuzz::write_seeds_if_asked([] {
    std::vector<std::uint8_t> boot;
    can::Frame wait;
    wait.data[0] = 9;
    fuzz::append_record(boot, kTime, wait);
    fuzz::append_record(boot, kFrame, canopen::encode_nmt(canopen::NmtCommand::kResetCommunication, 1));
    fuzz::append_record(boot, kTime, wait);
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_download(1, 0x1017, 0, 100, 2));
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_download(1, 0x1016, 1, 127u << 16 | 300u, 4));
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload(1, 0x1016, 1));
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_download(1, 0x6060, 0, 3, 1));
    fuzz::append_record(boot, kFrame, canopen::encode_nmt(canopen::NmtCommand::kStart, 1));
    fuzz::append_record(boot, kFrame, canopen::encode_heartbeat(127, canopen::NmtState::kOperational));
    for (const std::uint16_t controlword : {0x06, 0x07, 0x0F}) {
      can::Frame rpdo;
      rpdo.id = canopen::kRpdoBase[0] + 1;
      rpdo.len = 6;
      rpdo.data = {static_cast<std::uint8_t>(controlword), 0, 0xE8, 0x03, 0, 0, 0, 0};
      fuzz::append_record(boot, kFrame, rpdo);
      fuzz::append_record(boot, kFrame, canopen::encode_sync());
      fuzz::append_record(boot, kTime, wait);
    }
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload(1, 0x1008, 0));
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload_segment(1, false));
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload_segment(1, true));
    fuzz::append_record(boot, kFrame, canopen::encode_sdo_upload_segment(1, false));
    return std::vector<fuzz::Seed>{{"boot-and-run", boot}};
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  run(data, size);
  return 0;
}
