#include "daemon/commissioning.hpp"

#include <algorithm>
#include <cctype>

#include "drivers/canopen/protocol.hpp"

namespace afsd::daemon {

std::uint32_t PendingSdos::add(const dds::CommandSample& command, const SdoRequest& request,
                               canopen::TimePoint deadline) noexcept {
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    if (s.used) continue;
    // The slot in the low byte, a generation above it: a late result for an expired transfer
    // cannot finish the next one in the same slot.
    ++generation_;
    s.used = true;
    s.tag = (generation_ << 8) | static_cast<std::uint32_t>(i + 1);
    s.sdo = PendingSdo{command, request, deadline};
    return s.tag;
  }
  return 0;
}

bool PendingSdos::take(std::uint32_t tag, PendingSdo& out) noexcept {
  for (Slot& s : slots_) {
    if (!s.used || s.tag != tag) continue;
    out = s.sdo;
    s.used = false;
    return true;
  }
  return false;
}

bool PendingSdos::take_lost(canopen::TimePoint now, std::uint16_t node, PendingSdo& out) noexcept {
  for (Slot& s : slots_) {
    if (!s.used || (now < s.sdo.deadline && (node == 0 || s.sdo.request.node != node))) continue;
    out = s.sdo;
    s.used = false;
    return true;
  }
  return false;
}

void PendingSdos::release(std::uint32_t tag) noexcept {
  for (Slot& s : slots_) {
    if (s.used && s.tag == tag) s.used = false;
  }
}

namespace {

dds::CommandReplySample base_reply(const PendingSdo& sdo) noexcept { return dds::make_reply(sdo.command, false); }

void fail(dds::CommandReplySample& reply, const PendingSdo& sdo, std::uint32_t abort_code, const char* why) noexcept {
  reply.accepted = false;
  reply.sdo_abort_code = abort_code;
  reply.field.set("sdo");
  reply.reason.format("node %u, object 0x%04X:%u: SDO abort 0x%08X: %s", sdo.request.node, sdo.request.index,
                      sdo.request.sub, abort_code, why);
}

}  // namespace

dds::CommandReplySample sdo_reply(const PendingSdo& sdo, const canopen::SdoResult& result) noexcept {
  dds::CommandReplySample reply = base_reply(sdo);
  if (!result.ok()) {
    fail(reply, sdo, result.abort_code, canopen::sdo_abort_text(result.abort_code));
    return reply;
  }
  reply.accepted = true;
  if (!sdo.request.upload) return reply;
  reply.sdo_raw = result.value;
  reply.sdo_size = static_cast<std::uint32_t>(result.size);
  reply.sdo_value = dds::sdo_decode(sdo.command.sdo_type, result.value);
  if (result.size > 4 && result.data != nullptr) {
    // A visible string (0x1008): its bytes up to the first NUL, others shown as '?'.
    char text[sizeof reply.sdo_text.data] = {};
    const std::size_t n = std::min(result.size, sizeof text - 1);
    std::size_t i = 0;
    for (; i < n && result.data[i] != 0; ++i) {
      text[i] = std::isprint(result.data[i]) != 0 ? static_cast<char>(result.data[i]) : '?';
    }
    text[i] = '\0';
    reply.sdo_text.set(text);
  }
  return reply;
}

dds::CommandReplySample sdo_lost_reply(const PendingSdo& sdo, const char* why) noexcept {
  dds::CommandReplySample reply = base_reply(sdo);
  fail(reply, sdo, canopen::sdo_abort::kTimeout, why);
  return reply;
}

}  // namespace afsd::daemon
