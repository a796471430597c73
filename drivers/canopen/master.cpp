#include "drivers/canopen/master.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace afsd::canopen {

namespace {
// The identity objects read at boot, in this order: 0x1018 subs 1..4, then the device name.
struct IdentityObject {
  std::uint16_t index;
  std::uint8_t sub;
};
constexpr std::array<IdentityObject, 5> kIdentityObjects{
    {{0x1018, 1}, {0x1018, 2}, {0x1018, 3}, {0x1018, 4}, {0x1008, 0}}};
constexpr std::uint16_t kDeviceNameIndex = 0x1008;
}  // namespace

const char* to_string(BootStatus status) {
  switch (status) {
    case BootStatus::kOk: return "booted";
    case BootStatus::kNoBootUp: return "no boot-up message";
    case BootStatus::kConfigurationFailed: return "configuration by SDO failed";
    case BootStatus::kNotOperational: return "did not report operational after NMT start";
    case BootStatus::kVerificationFailed: return "a configuration write read back another value";
    case BootStatus::kIdentityUnreadable: return "reading the identity (0x1018 / 0x1008) by SDO failed";
    case BootStatus::kIdentityMismatch: return "the identity (0x1018) is not the one expected";
  }
  return "unknown";
}

const char* identity_field_name(std::uint8_t sub) {
  switch (sub) {
    case 1: return "vendor ID";
    case 2: return "product code";
    case 3: return "revision";
    case 4: return "serial number";
    default: return "identity";
  }
}

Master::Master(can::CanBus& bus, const MasterConfig& config) : bus_(bus), config_(config) {}

void Master::add_driver(Driver& driver) {
  const NodeId id = driver.node_id();
  if (id < 1 || id > kMaxNodeId)
    throw std::invalid_argument("CANopen node ID " + std::to_string(id) + " is outside 1..127");
  Node& n = nodes_[id];
  if (n.driver != nullptr)
    throw std::invalid_argument("CANopen node ID " + std::to_string(id) + " has a driver already");
  if (id == config_.master_node_id) {
    throw std::invalid_argument("CANopen node ID " + std::to_string(id) + " is the master's own (master_node_id)");
  }
  std::vector<SdoWrite> script;
  script.push_back({0x1017, 0, static_cast<std::uint32_t>(config_.heartbeat_producer_period.count()), 2});
  if (config_.produces_heartbeat()) {
    const std::chrono::milliseconds timeout = driver.master_consumer_timeout().count() > 0
                                                  ? driver.master_consumer_timeout()
                                                  : config_.drive_consumer_timeout;
    if (timeout <= config_.master_heartbeat_period || timeout.count() > 0xFFFF) {
      throw std::invalid_argument("consumer timeout " + std::to_string(timeout.count()) + " ms of node " +
                                  std::to_string(id) + " must exceed the master's heartbeat period " +
                                  std::to_string(config_.master_heartbeat_period.count()) + " ms and fit 65535 ms");
    }
    // CiA 301 0x1016 sub 1: bits 16..23 the producer's node ID, bits 0..15 the time in ms.
    const std::uint32_t consumer =
        static_cast<std::uint32_t>(config_.master_node_id) << 16 | static_cast<std::uint32_t>(timeout.count());
    script.push_back({0x1016, 1, consumer, 4, true});
  }
  n.driver = &driver;
  n.script = std::move(script);
  n.expected = driver.expected_identity();
  for (const SdoWrite& w : driver.boot_script()) n.script.push_back(w);
  registered_.push_back(id);
}

void Master::add_frame_observer(FrameObserver& observer) {
  if (observer_count_ == observers_.size()) {
    throw std::length_error("the CANopen master takes at most " + std::to_string(kMaxFrameObservers) +
                            " frame observers");
  }
  observers_[observer_count_++] = &observer;
}

void Master::observe(const can::Frame& frame, FrameDirection direction) noexcept {
  for (std::size_t i = 0; i < observer_count_; ++i) observers_[i]->on_frame(frame, direction);
}

void Master::send(const can::Frame& frame) {
  if (bus_.send(frame) != can::SendStatus::kOk) {
    ++stats_.send_failures;
    return;
  }
  observe(frame, FrameDirection::kSent);
}

bool Master::nmt(NmtCommand command, NodeId node) {
  if (node > kMaxNodeId) return false;
  send(encode_nmt(command, node));
  return true;
}

void Master::boot(TimePoint now) {
  for (NodeId id : registered_) boot_node(id, now);
}

void Master::boot_node(NodeId id, TimePoint now, NmtCommand reset) {
  if (id < 1 || id > kMaxNodeId || nodes_[id].driver == nullptr) return;
  Node& n = nodes_[id];
  n.boot_attempts = 0;
  n.heartbeat_seen = false;
  n.heartbeat_lost = false;
  // Transfers queued before the reset would hit a node that forgot its state; drop them.
  n.queue_size = 0;
  n.sdo = SdoPhase::kIdle;
  start_boot_attempt(n, now, reset);
}

void Master::start_boot_attempt(Node& n, TimePoint now, NmtCommand reset) {
  ++n.boot_attempts;
  n.boot = BootPhase::kWaitBootUp;
  n.boot_deadline = now + config_.boot_timeout;
  send(encode_nmt(reset, n.driver->node_id()));
}

void Master::boot_done(Node& n, BootResult result) {
  n.boot = result.ok() ? BootPhase::kBooted : BootPhase::kFailed;
  result.attempts = n.boot_attempts;
  result.identity = n.identity;
  n.driver->on_boot(result);
}

void Master::read_identity_step(Node& n, TimePoint now) {
  if (n.identity_step < kIdentityObjects.size()) {
    const IdentityObject& o = kIdentityObjects[n.identity_step];
    enqueue(n, SdoRequest{true, true, o.index, o.sub, 0, 0, 0});
    start_next_sdo(n, now);
    return;
  }
  if (n.expected) {
    const ExpectedIdentity& e = *n.expected;
    const NodeIdentity& found = n.identity;
    std::uint8_t sub = 0;
    std::uint32_t expected_value = 0, found_value = 0;
    if (found.vendor_id != e.vendor_id) {
      sub = 1, expected_value = e.vendor_id, found_value = found.vendor_id;
    } else if (found.product_code != e.product_code) {
      sub = 2, expected_value = e.product_code, found_value = found.product_code;
    } else if (e.serial_number && found.serial_number != *e.serial_number) {
      sub = 4, expected_value = *e.serial_number, found_value = found.serial_number;
    }
    if (sub != 0) {
      BootResult r{BootStatus::kIdentityMismatch, 0, 0x1018, sub, 0};
      r.written = expected_value;
      r.read_back = found_value;
      boot_done(n, r);
      return;
    }
  }
  n.boot = BootPhase::kConfiguring;
  n.script_step = 0;
  boot_step(n, now);
}

// One identity read ended: keep the value, then the next read or the comparison.
void Master::finish_identity_sdo(Node& n, const SdoRequest& done, std::uint32_t abort_code, TimePoint now) {
  if (abort_code != 0 && !(done.index == kDeviceNameIndex && abort_code != sdo_abort::kTimeout)) {
    boot_done(n, BootResult{BootStatus::kIdentityUnreadable, 0, done.index, done.sub, abort_code});
    return;
  }
  if (abort_code == 0) {
    std::uint32_t value = 0;
    for (std::size_t i = 0; i < 4 && i < n.upload_size; ++i)
      value |= static_cast<std::uint32_t>(n.upload[i]) << (8 * i);
    switch (done.index == kDeviceNameIndex ? 0 : done.sub) {
      case 1: n.identity.vendor_id = value; break;
      case 2: n.identity.product_code = value; break;
      case 3: n.identity.revision = value; break;
      case 4: n.identity.serial_number = value; break;
      default: {
        // A visible string, possibly NUL-padded; longer names are cut to the capacity.
        const std::uint8_t* begin = n.upload.data();
        const std::uint8_t* end =
            std::find(begin, begin + std::min(n.upload_size, NodeIdentity::kDeviceNameCapacity), 0);
        std::copy(begin, end, n.identity.device_name.begin());
        n.identity.device_name[static_cast<std::size_t>(end - begin)] = '\0';
        break;
      }
    }
  }
  ++n.identity_step;
  read_identity_step(n, now);
}

void Master::boot_step(Node& n, TimePoint now) {
  if (n.script_step < n.script.size()) {
    const SdoWrite& w = n.script[n.script_step];
    enqueue(n, SdoRequest{false, true, w.index, w.sub, w.value, w.size, 0});
    start_next_sdo(n, now);
    return;
  }
  send(encode_nmt(NmtCommand::kStart, n.driver->node_id()));
  if (config_.heartbeat_producer_period.count() == 0) {
    boot_done(n, BootResult{});
    return;
  }
  n.boot = BootPhase::kWaitOperational;
  n.boot_deadline = now + config_.boot_timeout;
}

bool Master::enqueue(Node& n, const SdoRequest& request) {
  if (n.queue_size == kSdoQueueDepth) return false;
  n.queue[(n.queue_head + n.queue_size) % kSdoQueueDepth] = request;
  ++n.queue_size;
  return true;
}

bool Master::sdo_download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
                          std::uint32_t tag) {
  if (node < 1 || node > kMaxNodeId || nodes_[node].driver == nullptr || size < 1 || size > 4) return false;
  return enqueue(nodes_[node], SdoRequest{false, false, index, sub, value, size, tag});
}

bool Master::sdo_upload(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t tag) {
  if (node < 1 || node > kMaxNodeId || nodes_[node].driver == nullptr) return false;
  return enqueue(nodes_[node], SdoRequest{true, false, index, sub, 0, 0, tag});
}

void Master::start_next_sdo(Node& n, TimePoint now) {
  if (n.sdo != SdoPhase::kIdle || n.queue_size == 0) return;
  n.active = n.queue[n.queue_head];
  n.queue_head = (n.queue_head + 1) % kSdoQueueDepth;
  --n.queue_size;
  n.sdo_attempts = 0;
  send_active_sdo(n, now);
}

void Master::send_active_sdo(Node& n, TimePoint now) {
  ++n.sdo_attempts;
  n.sdo_deadline = now + config_.sdo_timeout;
  n.upload_size = 0;
  n.toggle = false;
  const NodeId id = n.driver->node_id();
  if (n.active.upload) {
    n.sdo = SdoPhase::kUploadInit;
    send(encode_sdo_upload(id, n.active.index, n.active.sub));
  } else {
    n.sdo = SdoPhase::kDownload;
    send(encode_sdo_download(id, n.active.index, n.active.sub, n.active.value, n.active.size));
  }
}

// A boot-script transfer ended: the next step, the read-back of a verified write, or the failure.
void Master::finish_boot_sdo(Node& n, const SdoRequest& done, std::uint32_t abort_code, std::uint32_t value,
                             TimePoint now) {
  if (n.boot == BootPhase::kReadingIdentity) {
    finish_identity_sdo(n, done, abort_code, now);
    return;
  }
  if (n.boot != BootPhase::kConfiguring) return;  // a boot that was restarted meanwhile
  if (abort_code != 0) {
    boot_done(n, BootResult{BootStatus::kConfigurationFailed, 0, done.index, done.sub, abort_code});
    return;
  }
  const SdoWrite& w = n.script[n.script_step];
  if (w.verify && !done.upload) {
    enqueue(n, SdoRequest{true, true, w.index, w.sub, 0, 0, 0});
    start_next_sdo(n, now);
    return;
  }
  if (done.upload) {
    const std::uint32_t mask = w.size >= 4 ? 0xFFFFFFFFu : (1u << (8 * w.size)) - 1u;
    if ((value & mask) != (w.value & mask)) {
      BootResult r{BootStatus::kVerificationFailed, 0, w.index, w.sub, 0};
      r.written = w.value & mask;
      r.read_back = value;
      boot_done(n, r);
      return;
    }
  }
  ++n.script_step;
  boot_step(n, now);
}

void Master::finish_sdo(Node& n, std::uint32_t abort_code, std::uint32_t value, TimePoint now) {
  n.sdo = SdoPhase::kIdle;
  const SdoRequest done = n.active;
  if (done.boot) {
    finish_boot_sdo(n, done, abort_code, value, now);
  } else {
    SdoResult r;
    r.tag = done.tag;
    r.index = done.index;
    r.sub = done.sub;
    r.upload = done.upload;
    r.abort_code = abort_code;
    r.value = value;
    r.data = n.upload.data();
    r.size = n.upload_size;
    r.attempts = n.sdo_attempts;
    n.driver->on_sdo_result(r);
  }
  start_next_sdo(n, now);
}

void Master::abort_sdo(Node& n, std::uint32_t code, TimePoint now) {
  send(encode_sdo_abort(n.driver->node_id(), true, n.active.index, n.active.sub, code));
  finish_sdo(n, code, 0, now);
}

void Master::handle_sdo(Node& n, const can::Frame& frame, TimePoint now) {
  if (n.sdo == SdoPhase::kIdle) return;  // a late answer to a transfer already given up
  const auto msg = decode_sdo(frame, n.driver->node_id(), true);
  if (!msg) {
    abort_sdo(n, sdo_abort::kUnknownCommand, now);
    return;
  }
  const bool same_object = msg->index == n.active.index && msg->sub == n.active.sub;
  if (msg->command == SdoCommand::kAbort) {
    if (!same_object) {  // a late abort of an earlier transfer (see below)
      ++stats_.stale_sdo_answers;
      return;
    }
    finish_sdo(n, msg->value == 0 ? sdo_abort::kGeneral : msg->value, 0, now);
    return;
  }
  // A server answers every request it receives: after a request timed out and was sent again, the
  // answer to the first one can arrive during the next transfer. An answer naming another object,
  // or one that does not fit the transfer in progress (a write's answer during the read-back of the
  // same object), is that late one, not a protocol error of this transfer: dropped and counted.
  const bool names_an_object = msg->command == SdoCommand::kDownloadResponse ||
                               msg->command == SdoCommand::kUploadExpeditedResponse ||
                               msg->command == SdoCommand::kUploadSegmentedResponse;
  const bool fits_transfer = (n.sdo == SdoPhase::kDownload && msg->command == SdoCommand::kDownloadResponse) ||
                             (n.sdo == SdoPhase::kUploadInit && msg->command != SdoCommand::kDownloadResponse);
  if (names_an_object && !(same_object && fits_transfer)) {
    ++stats_.stale_sdo_answers;
    return;
  }
  switch (n.sdo) {
    case SdoPhase::kDownload:
      if (msg->command == SdoCommand::kDownloadResponse && same_object) {
        finish_sdo(n, 0, 0, now);
        return;
      }
      break;
    case SdoPhase::kUploadInit:
      if (msg->command == SdoCommand::kUploadExpeditedResponse && same_object) {
        const std::size_t size = msg->size == 0 ? 4 : msg->size;
        for (std::size_t i = 0; i < size; ++i) n.upload[i] = static_cast<std::uint8_t>(msg->value >> (8 * i));
        n.upload_size = size;
        finish_sdo(n, 0, msg->value, now);
        return;
      }
      if (msg->command == SdoCommand::kUploadSegmentedResponse && same_object) {
        if (msg->size_indicated && msg->value > kSdoUploadCapacity) {
          abort_sdo(n, sdo_abort::kOutOfMemory, now);
          return;
        }
        n.sdo = SdoPhase::kUploadSegment;
        n.toggle = false;
        n.sdo_deadline = now + config_.sdo_timeout;
        send(encode_sdo_upload_segment(n.driver->node_id(), n.toggle));
        return;
      }
      break;
    case SdoPhase::kUploadSegment:
      if (msg->command == SdoCommand::kUploadSegmentResponse) {
        if (msg->toggle != n.toggle) {
          abort_sdo(n, sdo_abort::kToggleBit, now);
          return;
        }
        if (n.upload_size + msg->size > kSdoUploadCapacity) {
          abort_sdo(n, sdo_abort::kOutOfMemory, now);
          return;
        }
        for (std::size_t i = 0; i < msg->size; ++i) n.upload[n.upload_size++] = msg->segment[i];
        if (msg->last) {
          std::uint32_t first = 0;
          for (std::size_t i = 0; i < 4 && i < n.upload_size; ++i)
            first |= static_cast<std::uint32_t>(n.upload[i]) << (8 * i);
          finish_sdo(n, 0, first, now);
          return;
        }
        n.toggle = !n.toggle;
        n.sdo_deadline = now + config_.sdo_timeout;
        send(encode_sdo_upload_segment(n.driver->node_id(), n.toggle));
        return;
      }
      break;
    case SdoPhase::kIdle: return;
  }
  abort_sdo(n, sdo_abort::kUnknownCommand, now);
}

void Master::handle_heartbeat(Node& n, NmtState state, TimePoint now) {
  n.last_heartbeat = now;
  n.heartbeat_seen = true;
  if (n.heartbeat_lost) {
    n.heartbeat_lost = false;
    n.driver->on_heartbeat_regained(now);
  }
  const NmtState previous = n.nmt;
  n.nmt = state;
  if (state != previous || state == NmtState::kBootUp) n.driver->on_nmt_state(state);
  if (state == NmtState::kBootUp) {
    if (n.boot == BootPhase::kReadingIdentity || n.boot == BootPhase::kConfiguring ||
        n.boot == BootPhase::kWaitOperational) {
      // A boot-up while the master boots the node: the one before was stale (sent before our
      // reset, received after it) and the node has only now come up, or it reset once more. What
      // was read or written went to a node that forgot it: begin again from this boot-up, not idle
      // (which would leave the boot waiting forever).
      n.sdo = SdoPhase::kIdle;
      n.queue_size = 0;
      n.boot = BootPhase::kWaitBootUp;
    }
    if (n.boot == BootPhase::kWaitBootUp) {
      n.boot = BootPhase::kReadingIdentity;
      n.identity_step = 0;
      n.identity = NodeIdentity{};
      read_identity_step(n, now);
    } else if (n.boot == BootPhase::kBooted) {
      n.boot = BootPhase::kIdle;  // the node reset itself: it lost its configuration
      n.sdo = SdoPhase::kIdle;
      n.queue_size = 0;
    }
    return;
  }
  if (state != NmtState::kOperational && n.boot == BootPhase::kBooted) {
    // Left operational by itself (e.g. its consumer lost the master's heartbeat): no PDOs flow
    // until it is booted again.
    n.boot = BootPhase::kIdle;
    return;
  }
  if (state == NmtState::kOperational && n.boot == BootPhase::kWaitOperational) {
    boot_done(n, BootResult{});
  }
}

void Master::handle(const can::Frame& frame, TimePoint now) {
  if (frame.extended || frame.rtr) {
    ++stats_.unhandled_frames;
    return;
  }
  const std::uint32_t function = frame.id & 0x780;
  const NodeId id = static_cast<NodeId>(frame.id & 0x7F);
  Node* n = (id >= 1 && nodes_[id].driver != nullptr) ? &nodes_[id] : nullptr;
  if (n == nullptr) {
    ++stats_.unhandled_frames;
    return;
  }
  switch (function) {
    case kHeartbeatBase:
      if (const auto hb = decode_heartbeat(frame)) {
        handle_heartbeat(*n, hb->state, now);
        return;
      }
      break;
    case kSdoTxBase: handle_sdo(*n, frame, now); return;
    case kEmcyBase:
      if (const auto emcy = decode_emcy(frame)) {
        ++stats_.emcy_received;
        n->driver->on_emcy(emcy->emcy, now);
        return;
      }
      ++stats_.malformed_emcy;
      return;
    case 0x180:
    case 0x280:
    case 0x380:
    case 0x480:
      if (n->boot == BootPhase::kBooted) {
        ++stats_.tpdos_received;
        n->driver->on_tpdo(static_cast<std::uint8_t>((function - 0x180) / 0x100 + 1), frame, now);
        return;
      }
      break;
    default: break;
  }
  ++stats_.unhandled_frames;
}

void Master::timers(Node& n, TimePoint now) {
  if (n.sdo != SdoPhase::kIdle && now >= n.sdo_deadline) {
    ++stats_.sdo_timeouts;
    // Tell the server we gave up, so a late segment does not continue a dead transfer.
    send(encode_sdo_abort(n.driver->node_id(), true, n.active.index, n.active.sub, sdo_abort::kTimeout));
    if (n.sdo_attempts <= config_.sdo_retries) {
      send_active_sdo(n, now);
    } else {
      finish_sdo(n, sdo_abort::kTimeout, 0, now);
    }
  }
  start_next_sdo(n, now);
  if ((n.boot == BootPhase::kWaitBootUp || n.boot == BootPhase::kWaitOperational) && now >= n.boot_deadline) {
    if (n.boot_attempts <= config_.boot_retries) {
      start_boot_attempt(n, now);
    } else {
      boot_done(n, BootResult{n.boot == BootPhase::kWaitBootUp ? BootStatus::kNoBootUp : BootStatus::kNotOperational, 0,
                              0, 0, 0});
    }
  }
  if (n.boot == BootPhase::kBooted && n.heartbeat_seen && !n.heartbeat_lost &&
      config_.heartbeat_producer_period.count() > 0 && now - n.last_heartbeat > config_.heartbeat_consumer_timeout) {
    n.heartbeat_lost = true;
    n.driver->on_heartbeat_lost(n.last_heartbeat, now);
  }
}

void Master::poll(TimePoint now) {
  can::Frame frame;
  for (std::size_t i = 0; i < kMaxFramesPerPoll && bus_.receive(frame); ++i) {
    observe(frame, FrameDirection::kReceived);
    handle(frame, now);
  }
  // After receiving: error frames and socket errors seen just now are reported in this same poll.
  const can::BusState state = bus_.state();
  if (state != bus_state_) {
    const can::BusState previous = bus_state_;
    bus_state_ = state;
    for (NodeId id : registered_) nodes_[id].driver->on_bus_state(previous, state);
  }
  for (NodeId id : registered_) timers(nodes_[id], now);
  if (config_.produces_heartbeat() && now >= next_master_heartbeat_) {
    send(encode_heartbeat(config_.master_node_id, NmtState::kOperational));
    ++stats_.heartbeats_sent;
    // From now, not from the schedule: after a stalled cycle one heartbeat goes out, not a burst.
    next_master_heartbeat_ = now + config_.master_heartbeat_period;
  }
}

bool Master::sync_and_write(TimePoint now) {
  if (!sync_started_) {
    sync_started_ = true;
    next_sync_ = now;
  }
  if (now < next_sync_) return false;
  bool any_booted = false;
  for (NodeId id : registered_) {
    Node& n = nodes_[id];
    if (n.boot != BootPhase::kBooted) continue;
    any_booted = true;
    const std::size_t count = n.driver->write_rpdos(rpdo_frames_);
    for (std::size_t i = 0; i < count && i < rpdo_frames_.size(); ++i) {
      send(rpdo_frames_[i]);
      ++stats_.rpdos_sent;
    }
  }
  // No SYNC while nobody is operational: it would only clutter the bus during boot. The schedule
  // keeps running, so the first SYNC after boot stays in phase.
  const bool sent = any_booted;
  if (sent) {
    send(encode_sync());
    ++stats_.syncs_sent;
    for (NodeId id : registered_) {
      if (nodes_[id].boot == BootPhase::kBooted) nodes_[id].driver->on_sync(now);
    }
  }
  next_sync_ += config_.sync_period;
  while (next_sync_ <= now) {
    next_sync_ += config_.sync_period;
    ++stats_.missed_syncs;
  }
  return sent;
}

bool Master::booted(NodeId node) const {
  return node >= 1 && node <= kMaxNodeId && nodes_[node].boot == BootPhase::kBooted;
}

bool Master::all_booted() const {
  for (NodeId id : registered_) {
    if (nodes_[id].boot != BootPhase::kBooted) return false;
  }
  return !registered_.empty();
}

bool Master::heartbeat_lost(NodeId node) const {
  return node >= 1 && node <= kMaxNodeId && nodes_[node].heartbeat_lost;
}
TimePoint Master::last_heartbeat(NodeId node) const {
  return node <= kMaxNodeId ? nodes_[node].last_heartbeat : TimePoint{};
}
const NodeIdentity& Master::identity(NodeId node) const { return nodes_[node <= kMaxNodeId ? node : 0].identity; }
NmtState Master::nmt_state(NodeId node) const { return node <= kMaxNodeId ? nodes_[node].nmt : NmtState::kBootUp; }

}  // namespace afsd::canopen
