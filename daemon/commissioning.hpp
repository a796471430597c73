// Commissioning through the daemon (docs/architecture.md section 6.3): the SDO transfers operators
// asked for over DDS (afsd-cmd sdo read / write), waiting for the master's result, and the reply each
// gets once its transfer ended. The master runs the transfer asynchronously with its own timeout and
// retries; the loop never waits for it. Loop thread only; fixed size, no allocation.
#pragma once

#include <array>
#include <cstdint>

#include "daemon/commands.hpp"
#include "drivers/canopen/driver.hpp"

namespace afsd::daemon {

struct PendingSdo {
  dds::CommandSample command;
  SdoRequest request;
  canopen::TimePoint deadline{};
};

class PendingSdos {
 public:
  static constexpr std::size_t kSlots = 4;

  // Takes a transfer; its tag for the master (never 0), or 0 when every slot is taken.
  std::uint32_t add(const dds::CommandSample& command, const SdoRequest& request, canopen::TimePoint deadline) noexcept;
  // Takes out the transfer of `tag`; false for a tag no slot holds (one that expired).
  bool take(std::uint32_t tag, PendingSdo& out) noexcept;
  // Takes out one transfer past its deadline at `now`, or one for `node` (0: none): the master
  // dropped those (it booted the node again) or never answered. False when there is none.
  bool take_lost(canopen::TimePoint now, std::uint16_t node, PendingSdo& out) noexcept;
  // Gives `tag`'s slot back (the master refused the transfer).
  void release(std::uint32_t tag) noexcept;

 private:
  struct Slot {
    bool used = false;
    std::uint32_t tag = 0;
    PendingSdo sdo;
  };
  std::array<Slot, kSlots> slots_{};
  std::uint32_t generation_ = 0;
};

// The reply to a transfer that ended: the value read (as the command's type reads it, with the
// bytes as text when there were more than 4), or the abort code with its CiA 301 text.
dds::CommandReplySample sdo_reply(const PendingSdo& sdo, const canopen::SdoResult& result) noexcept;
// The reply to one that got no result: `why`, with abort code 0x05040000 (SDO protocol timed out).
dds::CommandReplySample sdo_lost_reply(const PendingSdo& sdo, const char* why) noexcept;

}  // namespace afsd::daemon
