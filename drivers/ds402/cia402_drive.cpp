#include "drivers/ds402/cia402_drive.hpp"

#include <stdexcept>

namespace afsd::ds402 {

Cia402Drive::Cia402Drive(canopen::NodeId node, Cia402Layout layout) : Driver(node), layout_(std::move(layout)) {
  if (layout_.rpdos.size() > 4 || layout_.tpdos.size() > 4)
    throw std::invalid_argument("a CiA 402 drive has at most 4 RPDOs and 4 TPDOs");
}

std::vector<canopen::SdoWrite> Cia402Drive::boot_script() const {
  std::vector<canopen::SdoWrite> script;
  for (const auto& m : layout_.rpdos) canopen::append_pdo_configuration(node_id(), m, script);
  for (const auto& m : layout_.tpdos) canopen::append_pdo_configuration(node_id(), m, script);
  script.push_back({object::kModesOfOperation, 0, static_cast<std::uint8_t>(kProfileVelocityMode), 1});
  for (const auto& w : layout_.extra_boot_writes) script.push_back(w);
  return script;
}

std::size_t Cia402Drive::write_rpdos(std::span<can::Frame> out) {
  controlword_ = stepper_.controlword(feedback_.state);
  const bool run = feedback_.state == State::kOperationEnabled && stepper_.target() == Target::kOperationEnabled;
  const std::uint32_t velocity = static_cast<std::uint32_t>(run ? target_velocity_ : 0);
  std::size_t count = 0;
  for (const auto& m : layout_.rpdos) {
    if (!m.enabled || count == out.size()) continue;
    std::uint32_t values[8] = {};
    for (std::uint8_t i = 0; i < m.count; ++i) {
      if (m.entries[i].index == object::kControlword) values[i] = controlword_;
      if (m.entries[i].index == object::kTargetVelocity) values[i] = velocity;
    }
    canopen::pack_pdo(m, values, out[count++], node_id());
  }
  return count;
}

void Cia402Drive::on_tpdo(std::uint8_t number, const can::Frame& frame, canopen::TimePoint now) noexcept {
  for (const auto& m : layout_.tpdos) {
    if (m.number != number || !m.enabled) continue;
    std::uint32_t values[8] = {};
    if (!canopen::unpack_pdo(m, frame, values)) return;
    const State previous_state = feedback_.state;
    const std::uint16_t previous_error = feedback_.error_code;
    for (std::uint8_t i = 0; i < m.count; ++i) {
      const std::uint32_t v = values[i];
      switch (m.entries[i].index) {
        case object::kStatusword:
          feedback_.statusword = static_cast<std::uint16_t>(v);
          feedback_.state = decode_statusword(feedback_.statusword);
          break;
        case object::kVelocityActual: feedback_.velocity_actual = static_cast<std::int32_t>(v); break;
        case object::kTorqueActual:
          feedback_.torque_actual = static_cast<std::int16_t>(static_cast<std::uint16_t>(v));
          break;
        case object::kErrorCode: feedback_.error_code = static_cast<std::uint16_t>(v); break;
        case object::kModesOfOperationDisplay:
          feedback_.mode_display = static_cast<std::int8_t>(static_cast<std::uint8_t>(v));
          break;
        case object::kPositionActual: feedback_.position_actual = static_cast<std::int32_t>(v); break;
        default: break;
      }
    }
    feedback_.time = now;
    ++feedback_.updates;
    if (feedback_.state != previous_state) on_state_change(previous_state, feedback_.state, now);
    if (feedback_.error_code != previous_error) on_error_code(previous_error, feedback_.error_code, now);
    return;
  }
}

}  // namespace afsd::ds402
