// The loop's view of one ASD-A2 drive: it keeps what the loop asks every cycle (booted, heartbeat,
// NMT operational, the jam signature) and forwards each bus event to the loop. Each handler is
// noexcept, as Lely's driver interface has them: they run inside Master::poll() on the loop thread.
#pragma once

#include "dds/samples.hpp"
#include "drivers/asda_a2/asda_a2.hpp"
#include "drivers/canopen/master.hpp"

namespace afsd::daemon {

// Frames still flow: not bus-off, and the interface is up.
inline bool bus_usable(can::BusState s) { return s != can::BusState::kBusOff && s != can::BusState::kDown; }

class FeederLoop;

// An ASD-A2 drive whose bus events go to the loop. Handlers run inside Master::poll() on the loop
// thread.
class LoopDrive final : public asda_a2::AsdaA2Drive {
 public:
  LoopDrive(FeederLoop& loop, dds::DriveRole role, canopen::NodeId node, const asda_a2::Profile& profile)
      : AsdaA2Drive(node, profile), loop_(loop), role_(role) {}

  dds::DriveRole role() const { return role_; }
  bool boot_done() const { return boot_done_; }
  bool boot_ok() const { return boot_ok_; }
  bool heartbeat_ok() const { return !heartbeat_lost_; }
  // Booted and reporting NMT operational: its PDOs (feedback, targets) flow.
  bool operational() const { return operational_; }
  bool in_contact() const { return heartbeat_ok() && operational(); }
  void reboot_started() { boot_done_ = boot_ok_ = false; }
  // The jam signature: AL006/AL023 in 0x603F, which the intake takes only when two samples agree.
  // An overload EMCY alone is one frame, which junk can forge: it is reported, but the jam
  // supervisor acts on the drive's error code, which a real overload sets too.
  bool overloaded() const { return alarm() != nullptr && alarm()->jam_signature; }
  // EMCYs of 8 bytes dropped as junk (the master counts shorter ones): malformed
  // (canopen::emcy_well_formed), a code this drive does not send
  // (asda_a2::sends_emcy_code), or beyond Plausibility::emcy_max_per_s.
  std::uint64_t emcy_junk() const { return emcy_junk_; }

  void on_boot(const canopen::BootResult& result) noexcept override;
  void on_nmt_state(canopen::NmtState state) noexcept override;
  void on_heartbeat_lost(canopen::TimePoint last_seen, canopen::TimePoint now) noexcept override;
  void on_heartbeat_regained(canopen::TimePoint now) noexcept override;
  void on_emcy(const canopen::Emcy& emcy, canopen::TimePoint now) noexcept override;
  void on_bus_state(can::BusState previous, can::BusState current) noexcept override;
  void on_sdo_result(const canopen::SdoResult& result) noexcept override;

 protected:
  void on_state_change(ds402::State previous, ds402::State current, canopen::TimePoint now) noexcept override;
  void on_error_code(std::uint16_t previous, std::uint16_t current, canopen::TimePoint now) noexcept override;

 private:
  FeederLoop& loop_;
  dds::DriveRole role_;
  bool boot_done_ = false;
  bool boot_ok_ = false;
  bool heartbeat_lost_ = false;
  bool operational_ = false;
  std::uint64_t emcy_junk_ = 0;
  canopen::TimePoint emcy_window_start_{};  // the EMCY rate: EMCYs accepted in the current second
  int emcy_in_window_ = 0;
};

}  // namespace afsd::daemon
