// A simulated Delta ASD-A2 as a CANopen slave on any CanBus (SocketCAN or in-process): NMT with
// boot-up after a configurable boot delay, heartbeat producer (0x1017), an SDO server over the
// object dictionary the master uses (expedited both ways, segmented upload; aborts for unknown
// objects, read-only writes, bad sizes, mapping changes on an enabled PDO), PDOs as the master
// configures them (synchronous RPDOs take effect on the next SYNC, synchronous TPDOs go out after
// it), EMCY, the full CiA 402 state machine, a velocity loop with acceleration limit, actual torque
// from a Load, and an overload alarm (AL006) after the overload time.
//
// Heartbeat consumer (CiA 301 0x1016 sub 1: producer node << 16 | time_ms; 0 = off), as the master
// configures it at boot: monitoring starts with the first heartbeat of that node. When none comes
// for the time, the drive raises EMCY 0x8130 (AL180, heartbeat error) with 0x603F = 0x8130, runs the
// reaction 0x6007 says (0 none, 1 fault, 2 disable voltage, 3 quick stop ramp then switch on
// disabled) and leaves NMT operational for pre-operational (the CiA 301 default of 0x1029), so it
// takes no PDO, and so no controlword, until the master boots it again. 0x603F keeps 0x8130 until
// the master leaves switch on disabled again (or resets a fault).
//
// Faults on command for tests: mute the heartbeat, stop answering SDO, raise a given alarm, drop a
// share of the TPDOs, stop hearing the master's heartbeat. The fault setters may be called from any thread (they are
// atomics); step() and the state getters belong to the one thread that runs the drive (SimRigThread or a test).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/can/can_bus.hpp"
#include "drivers/canopen/pdo.hpp"
#include "drivers/canopen/protocol.hpp"
#include "drivers/ds402/cia402.hpp"

namespace afsd::sim {

using TimePoint = std::chrono::steady_clock::time_point;

// The mechanical load on the motor shaft.
class Load {
 public:
  struct State {
    double torque_percent = 0.0;  // magnitude, % of rated; the drive applies the sign of motion
    bool blocks_forward = false;  // the output cannot turn forward (a jammed screw)
  };
  virtual ~Load() = default;
  // Advances the load by dt_s at the given motor speed.
  virtual State update(double motor_rpm, double dt_s) = 0;
};

// A constant friction torque (the traverse).
class FrictionLoad final : public Load {
 public:
  explicit FrictionLoad(double torque_percent) : torque_percent_(torque_percent) {}
  State update(double motor_rpm, double dt_s) override;

 private:
  double torque_percent_;
};

struct SimDriveConfig {
  canopen::NodeId node_id = 1;
  std::string device_name = "ASDA-A2 (simulated)";  // 0x1008, read by segmented upload
  // 0x1018 subs 1..4: Delta's vendor ID and the ASD-A2 product code (asda_a2.hpp), the rest free.
  std::uint32_t vendor_id = asda_a2::kDeltaVendorId;
  std::uint32_t product_code = asda_a2::kProductCode;
  std::uint32_t revision = 1;
  std::uint32_t serial_number = 1;
  double velocity_unit_rpm = 0.1;            // 0x606C / 0x60FF unit
  double torque_unit_percent = 0.1;          // 0x6077 unit
  double acceleration_limit_rpm_s = 6000.0;  // motor side, profile velocity ramps
  double quick_stop_deceleration_rpm_s = 20000.0;
  std::chrono::milliseconds boot_delay{300};  // power-on / NMT reset to boot-up message
  double torque_limit_percent = 300.0;        // the drive's torque saturation
  double overload_torque_percent = 200.0;     // above this for overload_time: AL006
  std::chrono::milliseconds overload_time{500};
};

class SimDrive {
 public:
  // The drive powers on at the first step() and sends its boot-up message after boot_delay.
  SimDrive(can::CanBus& bus, const SimDriveConfig& config, Load& load);

  void step(TimePoint now);

  // Faults on command.
  void set_heartbeat_muted(bool muted) { heartbeat_muted_.store(muted, std::memory_order_relaxed); }
  void set_sdo_muted(bool muted) { sdo_muted_.store(muted, std::memory_order_relaxed); }
  void set_pdo_drop_share(double share) { pdo_drop_share_.store(share, std::memory_order_relaxed); }
  void raise_alarm(std::uint16_t code) { pending_alarm_.store(code, std::memory_order_relaxed); }
  // The drive stops hearing the master's heartbeat (a broken receive path): its consumer fires.
  void set_master_heartbeat_deaf(bool deaf) { master_heartbeat_deaf_.store(deaf, std::memory_order_relaxed); }

  const SimDriveConfig& config() const { return config_; }
  canopen::NmtState nmt_state() const { return nmt_; }
  ds402::State state() const { return state_; }
  double motor_rpm() const { return motor_rpm_; }
  double torque_percent() const { return torque_percent_; }
  std::uint16_t error_code() const { return error_code_; }
  std::uint64_t tpdos_dropped() const { return tpdos_dropped_; }
  // Times the master's heartbeat was lost, and how long it had been silent at the last one.
  std::uint64_t master_heartbeat_losses() const { return master_losses_; }
  double master_silence_ms() const { return master_silence_ms_; }
  // How far the last step() advanced: the consumer and the ramps look once per step, so a lost
  // heartbeat is found within its timeout plus that step, and a ramp ends within its time plus the
  // step that reached the target (afsd-sim-drive logs it with those events).
  double last_step_ms() const { return last_step_ms_; }
  std::int16_t abort_connection_option() const;  // 0x6007 as the master configured it

 private:
  struct Entry {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint8_t size;  // bytes; 0 for the string object
    bool writable;
    bool mappable;
    std::uint32_t value;
    std::uint32_t default_value;
  };
  struct UploadTransfer {
    bool active = false;
    bool toggle = false;
    std::size_t offset = 0;
  };

  Entry* find(std::uint16_t index, std::uint8_t sub);
  const Entry* find(std::uint16_t index, std::uint8_t sub) const;
  std::uint32_t get(std::uint16_t index, std::uint8_t sub) const;
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t value);
  void add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, bool writable, bool mappable, std::uint32_t value);
  void send(const can::Frame& frame);
  void power_on(TimePoint now);
  void reset_communication();
  void handle(const can::Frame& frame, TimePoint now);
  void handle_sdo(const can::Frame& frame);
  std::uint32_t check_write(const Entry& e, std::uint32_t value, std::uint8_t size);
  void on_sync();
  void apply_rpdo(int number, const can::Frame& frame);
  void apply_controlword(std::uint16_t controlword);
  void send_tpdos(bool sync);
  canopen::PdoMapping mapping(canopen::PdoDirection direction, int number);
  void physics(double dt_s);
  void raise(std::uint16_t code);
  void watch_master_heartbeat(const can::Frame& frame, TimePoint now);
  void on_master_heartbeat_lost(TimePoint now);
  void publish_objects();

  can::CanBus& bus_;
  SimDriveConfig config_;
  Load& load_;
  std::vector<Entry> od_;
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;
  bool powered_ = false;
  bool booted_ = false;
  TimePoint boot_at_{};
  TimePoint last_step_{};
  double last_step_ms_ = 0.0;
  TimePoint next_heartbeat_{};
  UploadTransfer upload_;
  std::array<can::Frame, 4> rpdo_buffer_{};
  std::array<bool, 4> rpdo_pending_{};
  std::array<std::uint32_t, 4> tpdo_sync_count_{};
  std::array<std::array<std::uint8_t, 8>, 4> tpdo_last_{};
  ds402::State state_ = ds402::State::kNotReadyToSwitchOn;
  std::uint16_t previous_controlword_ = 0;
  double motor_rpm_ = 0.0;
  double torque_percent_ = 0.0;
  double overload_s_ = 0.0;
  bool quick_stop_to_disabled_ = false;  // the lost-master quick stop ends in switch on disabled
  bool master_monitored_ = false;        // a heartbeat of the consumed node came since configuration
  TimePoint master_last_seen_{};
  std::uint64_t master_losses_ = 0;
  double master_silence_ms_ = 0.0;
  std::uint16_t error_code_ = 0;
  std::atomic<std::uint16_t> pending_alarm_{0};
  std::atomic<bool> heartbeat_muted_{false};
  std::atomic<bool> sdo_muted_{false};
  std::atomic<bool> master_heartbeat_deaf_{false};
  std::atomic<double> pdo_drop_share_{0.0};
  std::uint64_t drop_rng_ = 0x9E3779B97F4A7C15ull;
  std::uint64_t tpdos_dropped_ = 0;
};

}  // namespace afsd::sim
