// Commissioning through the daemon, which owns the bus (docs/architecture.md section 6.3): the
// operator's SDO transfers and NMT resets, and the drive identity on DDS. Loop thread; nothing here
// blocks or allocates.
#include "daemon/feeder_loop.hpp"

namespace afsd::daemon {

namespace {

// Longest an operator's transfer may wait for the master: its queue ahead of it, the transfer and
// the retries of each (a segmented upload's every segment has its own timeout). Past it the reply
// says so, whatever the master does later.
canopen::TimePoint sdo_deadline(const canopen::MasterConfig& config, canopen::TimePoint now) {
  constexpr int kTransfersAhead = static_cast<int>(PendingSdos::kSlots);
  constexpr int kSegments = 8;  // 0x1008's 48 characters: 7 segments and the initiation
  return now + config.sdo_timeout * ((config.sdo_retries + 1) * kTransfersAhead * kSegments);
}

}  // namespace

void FeederLoop::start_sdo(const dds::CommandSample& command, CommandOutcome& outcome,
                           canopen::TimePoint now) noexcept {
  const SdoRequest& r = outcome.sdo_request;
  const std::uint32_t tag = sdos_.add(command, r, sdo_deadline(master_.config(), now));
  const bool queued =
      tag != 0 &&
      (r.upload ? master_.sdo_upload(static_cast<canopen::NodeId>(r.node), r.index, r.sub, tag)
                : master_.sdo_download(static_cast<canopen::NodeId>(r.node), r.index, r.sub, r.value, r.size, tag));
  if (queued) return;
  if (tag != 0) sdos_.release(tag);
  outcome.accepted = false;
  outcome.sdo = false;
  outcome.field.set("kind");
  outcome.reason.format("%zu SDO transfers under way already: wait for their replies", PendingSdos::kSlots);
}

void FeederLoop::drive_sdo_result(LoopDrive&, const canopen::SdoResult& result) noexcept {
  PendingSdo sdo;
  if (!sdos_.take(result.tag, sdo)) return;  // it expired: its reply went out already
  finish_sdo(sdo, sdo_reply(sdo, result));
}

void FeederLoop::end_lost_sdos(canopen::TimePoint now, std::uint16_t node, const char* why) noexcept {
  PendingSdo sdo;
  while (sdos_.take_lost(now, node, sdo)) finish_sdo(sdo, sdo_lost_reply(sdo, why));
}

void FeederLoop::finish_sdo(const PendingSdo& sdo, const dds::CommandReplySample& reply) noexcept {
  recorder::SdoEvent event;
  event.command = sdo.command;
  event.done = reply.accepted;
  event.abort_code = reply.sdo_abort_code;
  if (!reply.accepted) event.abort_text.set(canopen::sdo_abort_text(reply.sdo_abort_code));
  event.value = reply.sdo_value;
  event.size = reply.sdo_size;
  log_event(event);
  if (!bridge_.push_reply(reply)) {
    log_.line(LogEvent::Level::kWarning, "reply to SDO command %llu lost: reply queue full",
              static_cast<unsigned long long>(sdo.command.command_id));
  }
  const char* what = sdo.request.upload ? "read" : "write";
  if (reply.accepted) {
    log_.line(LogEvent::Level::kInfo, "SDO %s of node %u object 0x%04X:%u for '%s': done (0x%08X)", what,
              sdo.request.node, sdo.request.index, sdo.request.sub, sdo.command.sender.data,
              sdo.request.upload ? reply.sdo_raw : sdo.request.value);
  } else {
    log_.line(LogEvent::Level::kWarning, "SDO %s for '%s': %s", what, sdo.command.sender.data, reply.reason.data);
  }
}

void FeederLoop::reset_node(canopen::NodeId node, canopen::TimePoint now) noexcept {
  boot_again(node == screw_.node_id() ? screw_ : traverse_, now, canopen::NmtCommand::kResetNode);
  drives_disabled_ = false;
  log_.line(LogEvent::Level::kInfo, "NMT reset node %u: the master boots it again", node);
  enter(Lifecycle::kBooting, "NMT reset of a drive by an operator");
}

void FeederLoop::boot_again(LoopDrive& drive, canopen::TimePoint now, canopen::NmtCommand reset) noexcept {
  drive.reboot_started();
  master_.boot_node(drive.node_id(), now, reset);
  end_lost_sdos(now, drive.node_id(), "the node is booted again");
}

void FeederLoop::publish_identity(const LoopDrive& drive, const canopen::NodeIdentity& identity) noexcept {
  dds::DriveIdentitySample s;
  s.node_id = drive.node_id();
  s.role = drive.role();
  s.vendor_id = identity.vendor_id;
  s.product_code = identity.product_code;
  s.revision = identity.revision;
  s.serial_number = identity.serial_number;
  s.device_name.set(identity.device_name.data());
  bridge_.push_drive_identity(s);
}

}  // namespace afsd::daemon
