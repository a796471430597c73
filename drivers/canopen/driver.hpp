// The per-node driver interface of the CANopen master, in the manner of Lely's BasicDriver: the
// master owns the protocol (boot, SDO, heartbeat, SYNC), a Driver owns what one slave means, and
// every bus event reaches the driver through exactly one handler.
//
// All handlers run inside Master::poll() / Master::sync_and_write(), i.e. on the caller's
// (real-time) thread: they must not block or allocate. Default implementations ignore the event.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "drivers/can/can_bus.hpp"
#include "drivers/canopen/pdo.hpp"
#include "drivers/canopen/protocol.hpp"

namespace afsd::canopen {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;

enum class BootStatus : std::uint8_t {
  kOk,
  kNoBootUp,             // no boot-up message within boot timeout, after all retries
  kConfigurationFailed,  // a boot-script SDO write aborted or timed out (see index/sub/abort_code)
  kNotOperational,       // NMT start sent, but no heartbeat said "operational" in time
  kVerificationFailed,   // a verified boot-script write read back another value (see written/read_back)
  kIdentityUnreadable,   // reading 0x1018 / 0x1008 aborted or timed out (see index/sub/abort_code)
  kIdentityMismatch,     // 0x1018 sub `sub` holds `read_back`, the driver expects `written`
};
const char* to_string(BootStatus status);

// What a node says it is (CiA 301 0x1018 identity object, 0x1008 manufacturer device name), read by
// the master after its boot-up message, before any configuration write.
struct NodeIdentity {
  static constexpr std::size_t kDeviceNameCapacity = 48;    // characters kept of 0x1008, NUL-terminated
  std::uint32_t vendor_id = 0;                              // 0x1018 sub 1
  std::uint32_t product_code = 0;                           // sub 2
  std::uint32_t revision = 0;                               // sub 3
  std::uint32_t serial_number = 0;                          // sub 4
  std::array<char, kDeviceNameCapacity + 1> device_name{};  // empty when the node has no 0x1008
};

// The name of a 0x1018 sub-index ("vendor ID", "product code", "revision", "serial number").
const char* identity_field_name(std::uint8_t sub);

// What a driver accepts (Driver::expected_identity()): a node answering another vendor ID, product
// code or (when given) serial number does not boot (BootStatus::kIdentityMismatch).
struct ExpectedIdentity {
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
  std::optional<std::uint32_t> serial_number;  // none: any serial
};

struct BootResult {
  BootStatus status = BootStatus::kOk;
  int attempts = 0;         // boot-up waits used (1 = first try)
  std::uint16_t index = 0;  // failed SDO write (kConfigurationFailed)
  std::uint8_t sub = 0;
  std::uint32_t abort_code = 0;
  // kVerificationFailed: the value written and the one read back; kIdentityMismatch: the value
  // expected in 0x1018 sub `sub` and the one the node holds.
  std::uint32_t written = 0;
  std::uint32_t read_back = 0;
  NodeIdentity identity{};  // as far as it was read (all of it when the boot got past the identity)
  bool ok() const { return status == BootStatus::kOk; }
};

struct SdoResult {
  std::uint32_t tag = 0;  // the caller's tag from sdo_download()/sdo_upload()
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  bool upload = false;
  std::uint32_t abort_code = 0;        // 0: success; else CiA 301 abort code (sdo_abort_text())
  std::uint32_t value = 0;             // uploaded value (LE) of an expedited upload or the first 4 bytes
  const std::uint8_t* data = nullptr;  // uploaded bytes, valid only during the handler
  std::size_t size = 0;
  int attempts = 0;  // requests sent (1 + retries used)
  bool ok() const { return abort_code == 0; }
};

class Driver {
 public:
  explicit Driver(NodeId node) : node_(node) {}
  virtual ~Driver() = default;
  Driver(const Driver&) = delete;
  Driver& operator=(const Driver&) = delete;

  NodeId node_id() const { return node_; }

  // The SDO writes the master performs after boot-up, before NMT start (PDO configuration, mode of
  // operation...). Read once by Master::add_driver(); build it in the constructor.
  virtual std::vector<SdoWrite> boot_script() const { return {}; }

  // The identity this node must have; none: any (it is still read and reported in BootResult).
  // Read once by Master::add_driver().
  virtual std::optional<ExpectedIdentity> expected_identity() const { return std::nullopt; }

  // How long this node may miss the master's heartbeat before it reacts by itself (written to its
  // 0x1016 at boot when the master produces a heartbeat); 0: the master's drive_consumer_timeout.
  virtual std::chrono::milliseconds master_consumer_timeout() const { return std::chrono::milliseconds{0}; }

  // Fills up to out.size() RPDO frames for this SYNC period; returns how many. Called once per
  // SYNC by Master::sync_and_write() while the node is booted.
  virtual std::size_t write_rpdos(std::span<can::Frame> out) {
    (void)out;
    return 0;
  }

  // The bus-event handlers below are noexcept, as in Lely's driver interface: they run inside
  // Master::poll() / sync_and_write() on the loop thread, where nothing may throw.

  // The master sent a SYNC at `sent` (after the RPDOs of write_rpdos()), while this node is booted:
  // a synchronous TPDO arriving after it is the node's state sampled at this SYNC.
  virtual void on_sync(TimePoint sent) noexcept { (void)sent; }

  // A TPDO (number 1..4) from this node arrived.
  virtual void on_tpdo(std::uint8_t number, const can::Frame& frame, TimePoint now) noexcept {
    (void)number, (void)frame, (void)now;
  }

  virtual void on_boot(const BootResult& result) noexcept { (void)result; }
  // Every NMT state the node's heartbeat reports when it differs from the last one.
  virtual void on_nmt_state(NmtState state) noexcept { (void)state; }
  // No heartbeat for heartbeat_consumer_timeout: `last_seen` is when the last one arrived.
  virtual void on_heartbeat_lost(TimePoint last_seen, TimePoint now) noexcept { (void)last_seen, (void)now; }
  virtual void on_heartbeat_regained(TimePoint now) noexcept { (void)now; }
  virtual void on_emcy(const Emcy& emcy, TimePoint now) noexcept { (void)emcy, (void)now; }
  virtual void on_sdo_result(const SdoResult& result) noexcept { (void)result; }
  virtual void on_bus_state(can::BusState previous, can::BusState current) noexcept { (void)previous, (void)current; }

 private:
  NodeId node_;
};

}  // namespace afsd::canopen
