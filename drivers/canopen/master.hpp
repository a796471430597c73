// CANopen master (CiA 301 client side) for a handful of slaves on one CanBus.
//
// Use (the daemon's loop, 500 Hz; every call below is non-blocking and allocation-free after setup):
//
//   // setup (may allocate, may throw can::CanError / std::invalid_argument)
//   can::SocketCanBus bus(drivers::socketcan_options(config));     // or an InProcessBus endpoint
//   canopen::Master master(bus, drivers::master_config(config));
//   struct Screw : asda_a2::AsdaA2Drive {                           // one explicit handler per event
//     using AsdaA2Drive::AsdaA2Drive;
//     void on_boot(const canopen::BootResult& r) noexcept override;  // booted, or why not
//     void on_heartbeat_lost(TimePoint last_seen, TimePoint now) noexcept override;
//     void on_heartbeat_regained(TimePoint now) noexcept override;
//     void on_emcy(const canopen::Emcy& e, TimePoint now) noexcept override;  // asda_a2::find_alarm(e.code)
//     void on_bus_state(can::BusState previous, can::BusState now) noexcept override;
//     void on_sdo_result(const canopen::SdoResult& r) noexcept override;
//     void on_state_change(ds402::State from, ds402::State to, TimePoint now) noexcept override;
//     void on_error_code(std::uint16_t previous, std::uint16_t now_code, TimePoint now) noexcept override;
//   } screw(1, drivers::screw_profile(config));
//   master.add_driver(screw);  master.add_driver(traverse);
//   master.boot(now);                     // starts boot of every node, returns at once
//
//   // every cycle
//   master.poll(now);                     // TPDOs -> drivers, heartbeats, EMCY, SDO; timers; events fire here
//   screw.feedback() / screw.actual_output_rpm() / traverse.actual_speed_mm_s() / ...actual_torque_percent()
//   screw.enable(); screw.quick_stop(); screw.disable(); screw.fault_reset();   // CiA 402 targets
//   screw.set_target_output_rpm(w); traverse.set_target_speed_mm_s(u);
//   master.sync_and_write(now);           // when SYNC is due: every booted driver's RPDOs, then SYNC
//
// Handlers run inside poll() / sync_and_write() on the loop thread: record, do not block or allocate.
// Simulation mode (can.interface: sim): open three endpoints of one can::InProcessBus, build a
// sim::SimRig(screw_ep, traverse_ep, drivers::rig_config(config), model) on two, run it with
// sim::SimRigThread(rig, 1ms), and give the third endpoint to the Master as above.
//
// Boot of one node: NMT reset communication, wait for its boot-up (boot_timeout, boot_retries more
// tries), read its identity by SDO (0x1018 subs 1..4, then 0x1008 by segmented upload; an abort of
// 0x1008, an optional object, leaves the name empty, any other failed read fails the boot with
// kIdentityUnreadable) and compare it with Driver::expected_identity() (kIdentityMismatch: nothing
// is written to a node that is not the one expected), write 0x1017 (heartbeat producer time), 0x1016 sub 1 (the node
// consumes the master's heartbeat, when the master produces one) and the driver's boot script by SDO, NMT start, wait
// for a heartbeat saying "operational"; the result, with the identity read, goes to Driver::on_boot(). Writes marked
// `verify` (0x1016 and the drive's reaction to a lost master, 0x6007) are read back: a node that kept another value
// fails the boot (kVerificationFailed). A booted node whose heartbeat reports a state other than operational (boot-up:
// it reset itself; pre-operational or stopped: e.g. it lost the master's heartbeat) reports on_nmt_state() and is
// un-booted: the owner calls boot_node() again when it wants it back. (Re)booting a node drops the SDO transfers queued
// for it without a result.
//
// Master heartbeat (CiA 301 heartbeat producer, COB-ID 0x700 + master_node_id, state operational):
// sent from poll() every master_heartbeat_period, so it stops when the owner's loop stops (a crashed
// or hung daemon) and each drive's consumer (0x1016) notices within its timeout.
//
// SYNC runs on an absolute schedule: the n-th SYNC is due at first + n * sync_period however late
// the calls come; periods that pass without a call are counted in statistics().missed_syncs.
//
// Frame observers (the daemon's flight recorder): every frame the master takes from the bus and
// every frame it put on the bus goes, unchanged, to each observer, in bus order, on the caller's
// thread. At most kMaxFrameObservers; they only record (no blocking, no allocation).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "drivers/can/can_bus.hpp"
#include "drivers/canopen/driver.hpp"

namespace afsd::canopen {

struct MasterConfig {
  std::chrono::microseconds sync_period{2000};
  std::chrono::milliseconds sdo_timeout{100};
  int sdo_retries = 2;                           // re-sends after a timeout (aborts are final)
  std::chrono::milliseconds boot_timeout{2000};  // per boot-up wait; slow drives need seconds
  int boot_retries = 2;
  std::chrono::milliseconds heartbeat_producer_period{100};  // written to 0x1017; 0 disables
  std::chrono::milliseconds heartbeat_consumer_timeout{250};
  // The master's own heartbeat; node 0 or period 0: none, and no node gets a consumer configured.
  NodeId master_node_id = 0;
  std::chrono::milliseconds master_heartbeat_period{100};
  // Written to each node's 0x1016 (Driver::master_consumer_timeout() may ask for another); must
  // exceed master_heartbeat_period.
  std::chrono::milliseconds drive_consumer_timeout{300};
  bool produces_heartbeat() const { return master_node_id != 0 && master_heartbeat_period.count() > 0; }
};

struct MasterStatistics {
  std::uint64_t syncs_sent = 0;
  std::uint64_t missed_syncs = 0;
  std::uint64_t rpdos_sent = 0;
  std::uint64_t tpdos_received = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t sdo_timeouts = 0;
  std::uint64_t stale_sdo_answers = 0;  // answers about another object than the transfer in progress, dropped
  std::uint64_t emcy_received = 0;
  std::uint64_t malformed_emcy = 0;  // on a node's EMCY COB-ID, but not 8 data bytes: junk, not decoded
  std::uint64_t unhandled_frames = 0;
  std::uint64_t heartbeats_sent = 0;  // the master's own
};

enum class FrameDirection : std::uint8_t { kReceived, kSent };

// A passive tap on the master's bus traffic. on_frame() runs inside poll() / sync_and_write() and
// every other call that sends, on the loop thread: it must not block, allocate or throw.
class FrameObserver {
 public:
  virtual ~FrameObserver() = default;
  // A frame received (before the master handles it) or sent (once the bus accepted it).
  virtual void on_frame(const can::Frame& frame, FrameDirection direction) noexcept = 0;
};

class Master {
 public:
  static constexpr std::size_t kSdoQueueDepth = 16;
  static constexpr std::size_t kSdoUploadCapacity = 256;  // bytes a segmented upload may bring
  static constexpr std::size_t kMaxFramesPerPoll = 512;   // bounds the time one poll() can take
  static constexpr std::size_t kMaxFrameObservers = 2;

  Master(can::CanBus& bus, const MasterConfig& config);

  // Setup: registers a driver for its node_id() and takes its boot script. Throws
  // std::invalid_argument for a node ID outside 1..127, one already taken or the master's own, or a
  // consumer timeout the master's heartbeat period cannot keep (or 0x1016 cannot hold).
  void add_driver(Driver& driver);
  // Setup: adds a frame observer (it must outlive the master). Throws std::length_error beyond
  // kMaxFrameObservers.
  void add_frame_observer(FrameObserver& observer);

  // Starts booting every registered node / one node. Non-blocking; the result arrives in
  // Driver::on_boot() during later poll() calls. `reset` is the NMT command of the first attempt
  // (kResetNode: the node's application too, as an operator's `afsd-cmd nmt reset` asks); retries
  // reset communication.
  void boot(TimePoint now);
  void boot_node(NodeId node, TimePoint now, NmtCommand reset = NmtCommand::kResetCommunication);

  // Processes every received frame and every timer (boot, SDO, heartbeat) due at `now`, and sends
  // the master's heartbeat when it is due.
  void poll(TimePoint now);

  // When a SYNC is due at `now`: sends the RPDOs of every booted driver, then the SYNC, so the
  // targets of all drives take effect on the same SYNC. Returns true when it sent a SYNC (none goes
  // out while no node is booted).
  bool sync_and_write(TimePoint now);

  bool nmt(NmtCommand command, NodeId node);  // node 0: all nodes

  // Queues an SDO transfer; false when the node is unknown or its queue (kSdoQueueDepth) is full.
  // The result arrives in Driver::on_sdo_result() with the given tag.
  bool sdo_download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
                    std::uint32_t tag = 0);
  bool sdo_upload(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t tag = 0);

  bool booted(NodeId node) const;
  bool all_booted() const;
  bool heartbeat_lost(NodeId node) const;
  TimePoint last_heartbeat(NodeId node) const;
  NmtState nmt_state(NodeId node) const;
  // The identity read at the node's last boot (zeros before one got that far).
  const NodeIdentity& identity(NodeId node) const;
  TimePoint next_sync() const { return next_sync_; }
  can::BusState bus_state() const { return bus_state_; }
  const can::CanBus& bus() const { return bus_; }
  const MasterStatistics& statistics() const { return stats_; }
  const MasterConfig& config() const { return config_; }

 private:
  enum class BootPhase : std::uint8_t {
    kIdle,
    kWaitBootUp,
    kReadingIdentity,
    kConfiguring,
    kWaitOperational,
    kBooted,
    kFailed
  };
  enum class SdoPhase : std::uint8_t { kIdle, kDownload, kUploadInit, kUploadSegment };
  struct SdoRequest {
    bool upload = false;
    bool boot = false;  // part of the boot script: the result goes to the boot sequence
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint32_t value = 0;
    std::uint8_t size = 0;
    std::uint32_t tag = 0;
  };
  struct Node {
    Driver* driver = nullptr;
    std::vector<SdoWrite> script;              // 0x1017 + the driver's boot script, built at add_driver()
    std::optional<ExpectedIdentity> expected;  // the driver's, taken at add_driver()
    BootPhase boot = BootPhase::kIdle;
    int boot_attempts = 0;
    std::size_t identity_step = 0;
    NodeIdentity identity;
    std::size_t script_step = 0;
    TimePoint boot_deadline{};
    bool heartbeat_seen = false;
    bool heartbeat_lost = false;
    TimePoint last_heartbeat{};
    NmtState nmt = NmtState::kBootUp;
    std::array<SdoRequest, kSdoQueueDepth> queue{};
    std::size_t queue_head = 0;
    std::size_t queue_size = 0;
    SdoPhase sdo = SdoPhase::kIdle;
    SdoRequest active{};
    int sdo_attempts = 0;
    TimePoint sdo_deadline{};
    bool toggle = false;
    std::array<std::uint8_t, kSdoUploadCapacity> upload{};
    std::size_t upload_size = 0;
  };

  void send(const can::Frame& frame);
  void observe(const can::Frame& frame, FrameDirection direction) noexcept;
  void handle(const can::Frame& frame, TimePoint now);
  void handle_heartbeat(Node& n, NmtState state, TimePoint now);
  void handle_sdo(Node& n, const can::Frame& frame, TimePoint now);
  bool enqueue(Node& n, const SdoRequest& request);
  void start_next_sdo(Node& n, TimePoint now);
  void send_active_sdo(Node& n, TimePoint now);
  void finish_sdo(Node& n, std::uint32_t abort_code, std::uint32_t value, TimePoint now);
  void abort_sdo(Node& n, std::uint32_t code, TimePoint now);
  void boot_step(Node& n, TimePoint now);
  void start_boot_attempt(Node& n, TimePoint now, NmtCommand reset = NmtCommand::kResetCommunication);
  void boot_done(Node& n, BootResult result);
  void read_identity_step(Node& n, TimePoint now);
  void finish_identity_sdo(Node& n, const SdoRequest& done, std::uint32_t abort_code, TimePoint now);
  void finish_boot_sdo(Node& n, const SdoRequest& done, std::uint32_t abort_code, std::uint32_t value, TimePoint now);
  void timers(Node& n, TimePoint now);

  can::CanBus& bus_;
  MasterConfig config_;
  std::array<Node, kMaxNodeId + 1> nodes_{};
  std::vector<NodeId> registered_;
  std::array<FrameObserver*, kMaxFrameObservers> observers_{};
  std::size_t observer_count_ = 0;
  std::array<can::Frame, 4> rpdo_frames_{};
  TimePoint next_sync_{};
  bool sync_started_ = false;
  TimePoint next_master_heartbeat_{};
  can::BusState bus_state_ = can::BusState::kErrorActive;
  MasterStatistics stats_;
};

}  // namespace afsd::canopen
