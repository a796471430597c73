// A CiA 402 drive in profile velocity mode as a CANopen driver: configures its PDOs and mode by SDO
// at boot, sends controlword + target velocity in its RPDO every SYNC, decodes statusword, actual
// velocity, actual torque and error code (0x603F) from its TPDOs, and reports every state change
// and every change of 0x603F.
//
// Commands (enable(), quick_stop(), set_target_velocity()...) only store what the next SYNC sends,
// so they are real-time safe. The target velocity goes out only while the drive is in, and asked
// for, Operation Enabled; otherwise the RPDO carries 0, so enabling never starts with a jump.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "drivers/canopen/driver.hpp"
#include "drivers/ds402/cia402.hpp"

namespace afsd::ds402 {

struct Cia402Layout {
  // RPDO entries may be 0x6040 (controlword) and 0x60FF (target velocity); TPDO entries 0x6041,
  // 0x606C, 0x6077, 0x603F, 0x6061, 0x6064. Other objects are mapped but ignored.
  std::vector<canopen::PdoMapping> rpdos;
  std::vector<canopen::PdoMapping> tpdos;
  // Further SDO writes after the PDOs and 0x6060 (profile acceleration, vendor parameters...).
  std::vector<canopen::SdoWrite> extra_boot_writes;
};

// Latest accepted values from the TPDOs. `updates` counts TPDO frames accepted.
struct Feedback {
  std::uint16_t statusword = 0;
  State state = State::kUnknown;
  std::int32_t velocity_actual = 0;  // drive units (0x606C)
  std::int16_t torque_actual = 0;    // drive units (0x6077)
  std::uint16_t error_code = 0;      // 0x603F
  std::int8_t mode_display = 0;      // 0x6061
  std::int32_t position_actual = 0;  // 0x6064
  // When the sample was taken: the SYNC a synchronous TPDO answers (the last one sent before it
  // arrived), else its arrival. A sample late after a stall of the loop is then not mistaken for a
  // jump over one period.
  canopen::TimePoint time{};
  std::uint64_t updates = 0;
};

// What the TPDO intake dropped (drivers/ds402/cia402_drive.cpp says the rules).
struct IntakeStatistics {
  std::uint64_t length_errors = 0;         // TPDOs whose length differs from their mapping: not decoded
  std::uint64_t implausible = 0;           // decoded, but implausible: feedback() held at the last good sample
  std::uint32_t implausible_in_a_row = 0;  // since the last accepted sample
};

class Cia402Drive : public canopen::Driver {
 public:
  Cia402Drive(canopen::NodeId node, Cia402Layout layout);

  void enable() { stepper_.request(Target::kOperationEnabled); }
  void disable() { stepper_.request(Target::kSwitchOnDisabled); }
  void quick_stop() { stepper_.request(Target::kQuickStop); }
  void request(Target target) { stepper_.request(target); }
  // Sends bit 7 low, then high (the rising edge) until the drive leaves Fault.
  void fault_reset() { stepper_.request_fault_reset(); }
  void set_target_velocity(std::int32_t drive_units) { target_velocity_ = drive_units; }

  Target target() const { return stepper_.target(); }
  std::int32_t target_velocity() const { return target_velocity_; }
  const Feedback& feedback() const { return feedback_; }
  State state() const { return feedback_.state; }
  std::uint16_t last_controlword() const { return controlword_; }
  const IntakeStatistics& intake() const { return intake_; }
  // The node (re)booted: the first sample of each TPDO is taken as it comes (nothing of this boot
  // to compare it with: a drive that stopped by itself reports why in it), the rules apply from
  // the second on. The counts stay.
  void restart_intake() noexcept;

  std::vector<canopen::SdoWrite> boot_script() const override;
  std::size_t write_rpdos(std::span<can::Frame> out) final;
  void on_sync(canopen::TimePoint sent) noexcept final { last_sync_ = sent; }
  void on_tpdo(std::uint8_t number, const can::Frame& frame, canopen::TimePoint now) noexcept final;

 protected:
  // Hooks for the owner; they run inside Master::poll() (real-time: no blocking, no allocation).
  virtual void on_state_change(State previous, State current, canopen::TimePoint now) noexcept {
    (void)previous, (void)current, (void)now;
  }
  virtual void on_error_code(std::uint16_t previous, std::uint16_t current, canopen::TimePoint now) noexcept {
    (void)previous, (void)current, (void)now;
  }
  // The owner's plausibility rule for the continuous values of a decoded sample against the last
  // accepted one (speed and torque limits, drivers/asda_a2); false: the sample is dropped.
  virtual bool plausible(const Feedback& last, const Feedback& candidate) const noexcept {
    (void)last, (void)candidate;
    return true;
  }

 private:
  Cia402Layout layout_;
  Stepper stepper_;
  std::int32_t target_velocity_ = 0;
  std::uint16_t controlword_ = controlword::kDisableVoltage;
  Feedback feedback_;
  IntakeStatistics intake_;
  // Per TPDO: a sample that changed the CiA 402 state or 0x603F, waiting for the next one to agree.
  struct Unconfirmed {
    bool waiting = false;
    State state = State::kUnknown;
    std::uint16_t error_code = 0;
  };
  std::array<Unconfirmed, 4> unconfirmed_{};
  std::array<bool, 4> tpdo_seen_{};                  // since the last restart_intake()
  std::array<canopen::TimePoint, 4> accepted_at_{};  // Feedback::time of each TPDO's last accepted sample
  std::optional<canopen::TimePoint> last_sync_;      // the last SYNC the master sent
  void implausible() noexcept;
};

}  // namespace afsd::ds402
