#include "drivers/sim/sim_drive.hpp"

#include "drivers/asda_a2/asda_a2.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace afsd::sim {

namespace obj = ds402::object;
using canopen::NmtState;
using canopen::PdoDirection;
namespace abort_code = canopen::sdo_abort;

namespace {
bool is_mapping_index(std::uint16_t index) {
  return (index >= 0x1600 && index <= 0x1603) || (index >= 0x1A00 && index <= 0x1A03);
}
bool is_communication_parameter(std::uint16_t index) { return index >= 0x1000 && index <= 0x1FFF; }
std::int32_t as_i32(std::uint32_t v) { return static_cast<std::int32_t>(v); }
}  // namespace

Load::State FrictionLoad::update(double motor_rpm, double dt_s) {
  (void)dt_s;
  return {std::abs(motor_rpm) > 0.0 ? torque_percent_ : 0.0, false};
}

SimDrive::SimDrive(can::CanBus& bus, const SimDriveConfig& config, Load& load)
    : bus_(bus), config_(config), load_(load) {
  const canopen::NodeId n = config_.node_id;
  add(0x1000, 0, 4, false, false, 0x00020192);  // CiA 402 drive, servo
  add(0x1001, 0, 1, false, true, 0);
  add(0x1008, 0, 0, false, false, 0);
  add(0x1016, 0, 1, false, false, 1);
  add(0x1016, 1, 4, true, false, 0);
  add(0x1017, 0, 2, true, false, 0);
  add(0x1018, 0, 1, false, false, 4);
  add(0x1018, 1, 4, false, false, config_.vendor_id);
  add(0x1018, 2, 4, false, false, config_.product_code);
  add(0x1018, 3, 4, false, false, config_.revision);
  add(0x1018, 4, 4, false, false, config_.serial_number);
  for (std::uint16_t k = 0; k < 4; ++k) {
    // Predefined connection set: PDO1 valid (controlword / statusword, event driven), 2..4 invalid.
    const std::uint32_t invalid = k == 0 ? 0 : canopen::kCobIdInvalid;
    add(0x1400 + k, 0, 1, false, false, 2);
    add(0x1400 + k, 1, 4, true, false, (canopen::kRpdoBase[k] + n) | invalid);
    add(0x1400 + k, 2, 1, true, false, canopen::kEventDriven);
    add(0x1600 + k, 0, 1, true, false, k == 0 ? 1 : 0);
    add(0x1800 + k, 0, 1, false, false, 2);
    add(0x1800 + k, 1, 4, true, false, (canopen::kTpdoBase[k] + n) | invalid);
    add(0x1800 + k, 2, 1, true, false, canopen::kEventDriven);
    add(0x1A00 + k, 0, 1, true, false, k == 0 ? 1 : 0);
    for (std::uint8_t s = 1; s <= 8; ++s) {
      add(0x1600 + k, s, 4, true, false, k == 0 && s == 1 ? (std::uint32_t{obj::kControlword} << 16 | 16) : 0);
      add(0x1A00 + k, s, 4, true, false, k == 0 && s == 1 ? (std::uint32_t{obj::kStatusword} << 16 | 16) : 0);
    }
  }
  add(asda_a2::parameter::kControlMode, 0, 2, true, false, asda_a2::parameter::kCanopenModeValue);
  add(asda_a2::parameter::kNodeId, 0, 2, false, false, n);  // set on the panel, not over the bus
  add(asda_a2::parameter::kBaudRate, 0, 2, false, false, static_cast<std::uint32_t>(asda_a2::baud_code(1000)));
  add(obj::kAbortConnectionOption, 0, 2, true, false, static_cast<std::uint16_t>(ds402::abort_connection::kNoAction));
  add(obj::kErrorCode, 0, 2, false, true, 0);
  add(obj::kControlword, 0, 2, true, true, 0);
  add(obj::kStatusword, 0, 2, false, true, 0);
  add(obj::kModesOfOperation, 0, 1, true, true, 0);
  add(obj::kModesOfOperationDisplay, 0, 1, false, true, 0);
  add(obj::kVelocityActual, 0, 4, false, true, 0);
  add(obj::kTorqueActual, 0, 2, false, true, 0);
  add(obj::kProfileAcceleration, 0, 4, true, false, 200);
  add(obj::kProfileDeceleration, 0, 4, true, false, 200);
  add(obj::kQuickStopDeceleration, 0, 4, true, false, 50);
  add(obj::kTargetVelocity, 0, 4, true, true, 0);
  std::sort(od_.begin(), od_.end(),
            [](const Entry& a, const Entry& b) { return a.index != b.index ? a.index < b.index : a.sub < b.sub; });
}

void SimDrive::add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, bool writable, bool mappable,
                   std::uint32_t value) {
  od_.push_back(Entry{index, sub, size, writable, mappable, value, value});
}

const SimDrive::Entry* SimDrive::find(std::uint16_t index, std::uint8_t sub) const {
  auto it = std::lower_bound(od_.begin(), od_.end(), std::pair{index, sub}, [](const Entry& e, const auto& key) {
    return e.index != key.first ? e.index < key.first : e.sub < key.second;
  });
  return (it != od_.end() && it->index == index && it->sub == sub) ? &*it : nullptr;
}

SimDrive::Entry* SimDrive::find(std::uint16_t index, std::uint8_t sub) {
  return const_cast<Entry*>(std::as_const(*this).find(index, sub));
}

std::uint32_t SimDrive::get(std::uint16_t index, std::uint8_t sub) const {
  const Entry* e = find(index, sub);
  return e ? e->value : 0;
}

void SimDrive::set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  if (Entry* e = find(index, sub)) e->value = value;
}

void SimDrive::send(const can::Frame& frame) { bus_.send(frame); }

void SimDrive::power_on(TimePoint now) {
  powered_ = true;
  booted_ = false;
  nmt_ = NmtState::kBootUp;
  boot_at_ = now + config_.boot_delay;
  upload_ = {};
  rpdo_pending_.fill(false);
}

void SimDrive::reset_communication() {
  for (Entry& e : od_) {
    if (is_communication_parameter(e.index)) e.value = e.default_value;
  }
  tpdo_sync_count_.fill(0);
  master_monitored_ = false;  // 0x1016 is back to 0: nothing consumed
}

void SimDrive::step(TimePoint now) {
  if (!powered_) {
    power_on(now);
    last_step_ = now;
  }
  const double dt_s = std::chrono::duration<double>(now - last_step_).count();
  last_step_ = now;
  last_step_ms_ = dt_s * 1e3;
  if (!booted_ && now >= boot_at_) {
    booted_ = true;
    nmt_ = NmtState::kPreOperational;
    if (state_ == ds402::State::kNotReadyToSwitchOn) state_ = ds402::State::kSwitchOnDisabled;
    send(canopen::encode_heartbeat(config_.node_id, NmtState::kBootUp));
    next_heartbeat_ = now;
  }
  if (dt_s > 0.0) physics(dt_s);
  publish_objects();
  can::Frame frame;
  while (bus_.receive(frame)) handle(frame, now);
  const std::uint32_t consumer = get(0x1016, 1);
  if (booted_ && master_monitored_ && (consumer & 0xFFFF) != 0 &&
      now - master_last_seen_ > std::chrono::milliseconds(consumer & 0xFFFF)) {
    on_master_heartbeat_lost(now);
  }
  if (booted_) {
    const std::uint32_t period_ms = get(0x1017, 0);
    if (period_ms > 0 && now >= next_heartbeat_) {
      if (!heartbeat_muted_.load(std::memory_order_relaxed)) send(canopen::encode_heartbeat(config_.node_id, nmt_));
      next_heartbeat_ = now + std::chrono::milliseconds(period_ms);
    }
    if (nmt_ == NmtState::kOperational) send_tpdos(false);
  }
}

void SimDrive::handle(const can::Frame& frame, TimePoint now) {
  if (frame.extended || frame.rtr) return;
  if (const auto nmt = canopen::decode_nmt(frame)) {
    if (nmt->node != 0 && nmt->node != config_.node_id) return;
    if (!booted_) return;  // still initialising: NMT is not served yet
    switch (nmt->command) {
      case canopen::NmtCommand::kStart: nmt_ = NmtState::kOperational; break;
      case canopen::NmtCommand::kStop: nmt_ = NmtState::kStopped; break;
      case canopen::NmtCommand::kEnterPreOperational: nmt_ = NmtState::kPreOperational; break;
      case canopen::NmtCommand::kResetNode:
        for (Entry& e : od_) e.value = e.default_value;
        state_ = ds402::State::kNotReadyToSwitchOn;
        error_code_ = 0;
        power_on(now);
        break;
      case canopen::NmtCommand::kResetCommunication:
        reset_communication();
        power_on(now);
        break;
    }
    return;
  }
  if (!booted_) return;
  watch_master_heartbeat(frame, now);  // the consumer works in every NMT state, stopped included
  if (nmt_ == NmtState::kStopped) return;
  if (canopen::is_sync(frame)) {
    if (nmt_ == NmtState::kOperational) on_sync();
    return;
  }
  if (frame.id == canopen::kSdoRxBase + config_.node_id) {
    if (!sdo_muted_.load(std::memory_order_relaxed)) handle_sdo(frame);
    return;
  }
  if (nmt_ != NmtState::kOperational) return;
  for (int k = 0; k < 4; ++k) {
    const std::uint32_t cob = get(static_cast<std::uint16_t>(0x1400 + k), 1);
    if ((cob & canopen::kCobIdInvalid) || frame.id != (cob & 0x7FF)) continue;
    const std::uint32_t type = get(static_cast<std::uint16_t>(0x1400 + k), 2);
    if (type <= 240) {
      rpdo_buffer_[k] = frame;
      rpdo_pending_[k] = true;
    } else {
      apply_rpdo(k + 1, frame);
    }
    return;
  }
}

void SimDrive::watch_master_heartbeat(const can::Frame& frame, TimePoint now) {
  const std::uint32_t consumer = get(0x1016, 1);
  if ((consumer & 0xFFFF) == 0 || frame.id != canopen::kHeartbeatBase + ((consumer >> 16) & 0x7F)) return;
  if (!canopen::decode_heartbeat(frame) || master_heartbeat_deaf_.load(std::memory_order_relaxed)) return;
  master_last_seen_ = now;
  master_monitored_ = true;
}

std::int16_t SimDrive::abort_connection_option() const {
  return static_cast<std::int16_t>(get(obj::kAbortConnectionOption, 0));
}

void SimDrive::on_master_heartbeat_lost(TimePoint now) {
  master_monitored_ = false;  // the next heartbeat arms the consumer again
  ++master_losses_;
  master_silence_ms_ = std::chrono::duration<double, std::milli>(now - master_last_seen_).count();
  constexpr std::uint16_t kHeartbeatError = 0x8130;  // CiA 301: life guard or heartbeat error (AL180)
  const std::int16_t reaction = abort_connection_option();
  if (reaction == ds402::abort_connection::kFault) {
    raise(kHeartbeatError);  // EMCY, fault reaction (quick stop ramp), fault
  } else {
    error_code_ = kHeartbeatError;
    canopen::Emcy emcy;
    emcy.code = kHeartbeatError;
    emcy.error_register = 0x11;  // generic and communication error
    if (nmt_ != NmtState::kStopped) send(canopen::encode_emcy(config_.node_id, emcy));
    const bool enabled = state_ == ds402::State::kOperationEnabled;
    const bool switched_on = enabled || state_ == ds402::State::kSwitchedOn || state_ == ds402::State::kReadyToSwitchOn;
    if (reaction == ds402::abort_connection::kDisableVoltage &&
        (switched_on || state_ == ds402::State::kQuickStopActive)) {
      state_ = ds402::State::kSwitchOnDisabled;  // no torque: the motor runs down
    } else if (reaction == ds402::abort_connection::kQuickStop && enabled) {
      state_ = ds402::State::kQuickStopActive;
      quick_stop_to_disabled_ = true;
    } else if (reaction == ds402::abort_connection::kQuickStop && switched_on) {
      state_ = ds402::State::kSwitchOnDisabled;  // CiA 402 transitions 7 and 10: nothing turns
    }
  }
  if (nmt_ == NmtState::kOperational) nmt_ = NmtState::kPreOperational;
  rpdo_pending_.fill(false);
}

std::uint32_t SimDrive::check_write(const Entry& e, std::uint32_t value, std::uint8_t size) {
  if (!e.writable) return abort_code::kReadOnly;
  if (size != e.size) return abort_code::kLengthMismatch;
  if (e.index == obj::kAbortConnectionOption) {
    const auto option = static_cast<std::int16_t>(value);
    // The manufacturer-specific (negative) options are not simulated.
    return option >= ds402::abort_connection::kNoAction && option <= ds402::abort_connection::kQuickStop
               ? 0
               : abort_code::kInvalidValue;
  }
  if (!is_mapping_index(e.index)) return 0;
  const std::uint16_t comm = static_cast<std::uint16_t>(e.index - 0x200);  // 0x16xx -> 0x14xx, 0x1Axx -> 0x18xx
  if (!(get(comm, 1) & canopen::kCobIdInvalid)) return abort_code::kParameterIncompatible;  // disable it first
  if (e.sub != 0) {
    if (value == 0) return 0;
    const Entry* target = find(static_cast<std::uint16_t>(value >> 16), static_cast<std::uint8_t>(value >> 8));
    if (target == nullptr) return abort_code::kNoObject;
    if (!target->mappable || (value & 0xFF) != target->size * 8u) return abort_code::kNotMappable;
    return 0;
  }
  if (value > 8) return abort_code::kPdoTooLong;
  unsigned bits = 0;
  for (std::uint32_t s = 1; s <= value; ++s) bits += get(e.index, static_cast<std::uint8_t>(s)) & 0xFF;
  return bits > 64 ? abort_code::kPdoTooLong : 0;
}

void SimDrive::handle_sdo(const can::Frame& frame) {
  const canopen::NodeId n = config_.node_id;
  const auto msg = canopen::decode_sdo(frame, n, false);
  if (!msg) {
    send(canopen::encode_sdo_abort(n, false, 0, 0, abort_code::kUnknownCommand));
    return;
  }
  switch (msg->command) {
    case canopen::SdoCommand::kAbort: upload_ = {}; return;
    case canopen::SdoCommand::kDownloadRequest: {
      Entry* e = find(msg->index, msg->sub);
      std::uint32_t code = 0;
      if (e == nullptr) {
        code = find(msg->index, 0) ? abort_code::kNoSubIndex : abort_code::kNoObject;
      } else {
        code = check_write(*e, msg->value, msg->size);
      }
      if (code != 0) {
        send(canopen::encode_sdo_abort(n, false, msg->index, msg->sub, code));
        return;
      }
      e->value = msg->value;
      if (msg->index == obj::kControlword) apply_controlword(static_cast<std::uint16_t>(msg->value));
      send(canopen::encode_sdo_download_response(n, msg->index, msg->sub));
      return;
    }
    case canopen::SdoCommand::kUploadRequest: {
      Entry* e = find(msg->index, msg->sub);
      if (e == nullptr) {
        send(canopen::encode_sdo_abort(n, false, msg->index, msg->sub,
                                       find(msg->index, 0) ? abort_code::kNoSubIndex : abort_code::kNoObject));
        return;
      }
      if (e->size == 0) {  // the string object goes segmented
        upload_ = {true, false, 0};
        send(canopen::encode_sdo_upload_segmented(n, msg->index, msg->sub,
                                                  static_cast<std::uint32_t>(config_.device_name.size())));
        return;
      }
      send(canopen::encode_sdo_upload_expedited(n, msg->index, msg->sub, e->value, e->size));
      return;
    }
    case canopen::SdoCommand::kUploadSegmentRequest: {
      if (!upload_.active) {
        send(canopen::encode_sdo_abort(n, false, 0, 0, abort_code::kUnknownCommand));
        return;
      }
      if (msg->toggle != upload_.toggle) {
        upload_ = {};
        send(canopen::encode_sdo_abort(n, false, 0x1008, 0, abort_code::kToggleBit));
        return;
      }
      const std::string& text = config_.device_name;
      const std::size_t chunk = std::min<std::size_t>(7, text.size() - upload_.offset);
      const bool last = upload_.offset + chunk >= text.size();
      send(canopen::encode_sdo_upload_segment_response(
          n, upload_.toggle, reinterpret_cast<const std::uint8_t*>(text.data()) + upload_.offset,
          static_cast<std::uint8_t>(chunk), last));
      upload_.offset += chunk;
      upload_.toggle = !upload_.toggle;
      if (last) upload_ = {};
      return;
    }
    default: send(canopen::encode_sdo_abort(n, false, msg->index, msg->sub, abort_code::kUnknownCommand)); return;
  }
}

canopen::PdoMapping SimDrive::mapping(PdoDirection direction, int number) {
  canopen::PdoMapping m;
  m.direction = direction;
  m.number = static_cast<std::uint8_t>(number);
  const std::uint16_t map_index =
      static_cast<std::uint16_t>((direction == PdoDirection::kReceive ? 0x1600 : 0x1A00) + number - 1);
  const std::uint32_t count = std::min<std::uint32_t>(get(map_index, 0), 8);
  for (std::uint8_t s = 1; s <= count; ++s) {
    const std::uint32_t v = get(map_index, s);
    m.entries[m.count++] = {static_cast<std::uint16_t>(v >> 16), static_cast<std::uint8_t>(v >> 8),
                            static_cast<std::uint8_t>(v)};
  }
  return m;
}

void SimDrive::apply_rpdo(int number, const can::Frame& frame) {
  const canopen::PdoMapping m = mapping(PdoDirection::kReceive, number);
  std::uint32_t values[8] = {};
  if (!canopen::unpack_pdo(m, frame, values)) return;  // wrong length: not processed (CiA 301)
  for (std::uint8_t i = 0; i < m.count; ++i) set(m.entries[i].index, m.entries[i].sub, values[i]);
  apply_controlword(static_cast<std::uint16_t>(get(obj::kControlword, 0)));
}

void SimDrive::apply_controlword(std::uint16_t cw) {
  // An alarm is acknowledged by the fault reset edge; the cause (a jam) may raise it again. The
  // lost-master error, which leaves the drive in switch on disabled, by the master switching it on.
  const ds402::State before = state_;
  state_ = ds402::slave_transition(state_, previous_controlword_, cw, true);
  const bool fault_reset = (before == ds402::State::kFault || before == ds402::State::kFaultReactionActive) &&
                           state_ == ds402::State::kSwitchOnDisabled;
  const bool switched_on_again = before == ds402::State::kSwitchOnDisabled && state_ == ds402::State::kReadyToSwitchOn;
  if (state_ != ds402::State::kQuickStopActive) quick_stop_to_disabled_ = false;
  if (error_code_ != 0 && (fault_reset || switched_on_again)) {
    error_code_ = 0;
    overload_s_ = 0.0;
    send(canopen::encode_emcy(config_.node_id, canopen::Emcy{}));
  }
  previous_controlword_ = cw;
}

void SimDrive::on_sync() {
  for (int k = 0; k < 4; ++k) {
    if (!rpdo_pending_[k]) continue;
    rpdo_pending_[k] = false;
    apply_rpdo(k + 1, rpdo_buffer_[k]);
  }
  publish_objects();
  send_tpdos(true);
}

void SimDrive::send_tpdos(bool sync) {
  for (int k = 0; k < 4; ++k) {
    const std::uint16_t comm = static_cast<std::uint16_t>(0x1800 + k);
    const std::uint32_t cob = get(comm, 1);
    if (cob & canopen::kCobIdInvalid) continue;
    const std::uint32_t type = get(comm, 2);
    const bool synchronous = type >= 1 && type <= 240;
    if (synchronous != sync && !(sync && type == 0)) continue;
    if (synchronous && ++tpdo_sync_count_[k] < type) continue;
    tpdo_sync_count_[k] = 0;
    const canopen::PdoMapping m = mapping(PdoDirection::kTransmit, k + 1);
    std::uint32_t values[8] = {};
    for (std::uint8_t i = 0; i < m.count; ++i) values[i] = get(m.entries[i].index, m.entries[i].sub);
    can::Frame f;
    canopen::pack_pdo(m, values, f, config_.node_id);
    f.id = cob & 0x7FF;
    if (!synchronous) {  // event driven (and acyclic): only on change
      if (f.data == tpdo_last_[k]) continue;
      tpdo_last_[k] = f.data;
    }
    drop_rng_ = drop_rng_ * 6364136223846793005ull + 1442695040888963407ull;
    const double drop_share = pdo_drop_share_.load(std::memory_order_relaxed);
    if (drop_share > 0.0 && static_cast<double>(drop_rng_ >> 11) * 0x1.0p-53 < drop_share) {
      ++tpdos_dropped_;
      continue;
    }
    send(f);
  }
}

void SimDrive::raise(std::uint16_t code) {
  if (error_code_ == code && (state_ == ds402::State::kFault || state_ == ds402::State::kFaultReactionActive)) return;
  error_code_ = code;
  const bool powered = state_ == ds402::State::kOperationEnabled || state_ == ds402::State::kQuickStopActive;
  state_ = powered ? ds402::State::kFaultReactionActive : ds402::State::kFault;
  canopen::Emcy emcy;
  emcy.code = code;
  emcy.error_register = 0x01;  // generic error
  if (booted_ && nmt_ != NmtState::kStopped) send(canopen::encode_emcy(config_.node_id, emcy));
}

void SimDrive::physics(double dt_s) {
  if (const std::uint16_t alarm = pending_alarm_.exchange(0, std::memory_order_relaxed); alarm != 0) raise(alarm);
  const bool velocity_mode = static_cast<std::int8_t>(get(obj::kModesOfOperation, 0)) == ds402::kProfileVelocityMode;
  double target_rpm = 0.0;
  double rate_rpm_s = config_.acceleration_limit_rpm_s;
  bool powered = true;
  switch (state_) {
    case ds402::State::kOperationEnabled:
      target_rpm = velocity_mode ? as_i32(get(obj::kTargetVelocity, 0)) * config_.velocity_unit_rpm : 0.0;
      break;
    case ds402::State::kQuickStopActive:
    case ds402::State::kFaultReactionActive: rate_rpm_s = config_.quick_stop_deceleration_rpm_s; break;
    default:
      powered = false;  // no torque: the motor runs down against the load
      break;
  }
  const double max_change = rate_rpm_s * dt_s;
  motor_rpm_ += std::clamp(target_rpm - motor_rpm_, -max_change, max_change);
  const Load::State load = load_.update(motor_rpm_, dt_s);
  if (load.blocks_forward && motor_rpm_ > 0.0) motor_rpm_ = 0.0;  // stalled against the jam
  double torque = powered ? std::min(load.torque_percent, config_.torque_limit_percent) : 0.0;
  if (motor_rpm_ < 0.0 || (motor_rpm_ == 0.0 && target_rpm < 0.0)) torque = -torque;
  torque_percent_ = torque;
  if (std::abs(torque) >= config_.overload_torque_percent) {
    overload_s_ += dt_s;
    if (overload_s_ >= std::chrono::duration<double>(config_.overload_time).count())
      raise(asda_a2::kOverloadCode);  // AL006
  } else {
    overload_s_ = std::max(0.0, overload_s_ - dt_s);
  }
  if (state_ == ds402::State::kFaultReactionActive && motor_rpm_ == 0.0) state_ = ds402::State::kFault;
  if (state_ == ds402::State::kQuickStopActive && quick_stop_to_disabled_ && motor_rpm_ == 0.0) {
    state_ = ds402::State::kSwitchOnDisabled;  // 0x605A option 2: quick stop ramp, then switch on disabled
    quick_stop_to_disabled_ = false;
  }
}

void SimDrive::publish_objects() {
  std::uint16_t sw = ds402::statusword::bits_of(state_) | ds402::statusword::kRemote;
  const double target_rpm = as_i32(get(obj::kTargetVelocity, 0)) * config_.velocity_unit_rpm;
  if (state_ == ds402::State::kOperationEnabled && std::abs(target_rpm - motor_rpm_) <= 1.0) {
    sw |= ds402::statusword::kTargetReached;
  }
  set(obj::kStatusword, 0, sw);
  set(obj::kVelocityActual, 0,
      static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(motor_rpm_ / config_.velocity_unit_rpm))));
  set(obj::kTorqueActual, 0,
      static_cast<std::uint16_t>(
          static_cast<std::int16_t>(std::lround(torque_percent_ / config_.torque_unit_percent))));
  set(obj::kErrorCode, 0, error_code_);
  set(0x1001, 0, error_code_ != 0 ? 0x01 : 0x00);
  set(obj::kModesOfOperationDisplay, 0, get(obj::kModesOfOperation, 0));
}

}  // namespace afsd::sim
