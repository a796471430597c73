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

// The TPDO intake, the rules of a careful master on a bus that may carry junk:
// - a TPDO whose length differs from its mapping is not decoded (canopen::unpack_pdo), only counted;
// - a statusword that decodes to no CiA 402 state is implausible;
// - a sample that changes the CiA 402 state or the error code (0x603F) is taken only when the next
//   sample of the same TPDO (one SYNC period later) agrees: a real change persists, one corrupted
//   frame does not, and acting on it (a controlword for another state, an alarm) would be wrong;
//   one the next sample takes back counts as implausible (one that moves on to a further change is
//   dropped, and the further change waits for its own confirmation);
// - the owner's plausible() judges speed and torque against the last accepted sample, over the
//   time between the two (Feedback::time: for synchronous TPDOs the SYNCs they answer, so a sample
//   that arrives late after a stall of the loop, and the one after it, are judged over the time
//   the drive really had);
// - the first sample of each TPDO after restart_intake() (a boot) is taken as it comes.
// An implausible sample leaves feedback() at the last good one.
void Cia402Drive::on_tpdo(std::uint8_t number, const can::Frame& frame, canopen::TimePoint now) noexcept {
  for (const auto& m : layout_.tpdos) {
    if (m.number != number || !m.enabled) continue;
    std::uint32_t values[8] = {};
    if (!canopen::unpack_pdo(m, frame, values)) {
      ++intake_.length_errors;
      return;
    }
    Feedback candidate = feedback_;
    bool has_statusword = false;  // what this TPDO maps of the state and 0x603F
    bool has_error_code = false;
    for (std::uint8_t i = 0; i < m.count; ++i) {
      const std::uint32_t v = values[i];
      switch (m.entries[i].index) {
        case object::kStatusword:
          candidate.statusword = static_cast<std::uint16_t>(v);
          candidate.state = decode_statusword(candidate.statusword);
          has_statusword = true;
          break;
        case object::kVelocityActual: candidate.velocity_actual = static_cast<std::int32_t>(v); break;
        case object::kTorqueActual:
          candidate.torque_actual = static_cast<std::int16_t>(static_cast<std::uint16_t>(v));
          break;
        case object::kErrorCode:
          candidate.error_code = static_cast<std::uint16_t>(v);
          has_error_code = true;
          break;
        case object::kModesOfOperationDisplay:
          candidate.mode_display = static_cast<std::int8_t>(static_cast<std::uint8_t>(v));
          break;
        case object::kPositionActual: candidate.position_actual = static_cast<std::int32_t>(v); break;
        default: break;
      }
    }
    const bool synchronous = m.transmission_type >= 1 && m.transmission_type <= 240;
    candidate.time = synchronous && last_sync_ ? *last_sync_ : now;
    const bool first = !tpdo_seen_[number - 1];
    tpdo_seen_[number - 1] = true;
    if (has_statusword && candidate.state == State::kUnknown) {
      implausible();
      return;
    }
    Unconfirmed& waiting = unconfirmed_[number - 1];
    // Only what this TPDO carries: another TPDO may change the rest meanwhile.
    const bool changes = (has_statusword && candidate.state != feedback_.state) ||
                         (has_error_code && candidate.error_code != feedback_.error_code);
    const bool confirms = waiting.waiting && (!has_statusword || waiting.state == candidate.state) &&
                          (!has_error_code || waiting.error_code == candidate.error_code);
    // The change the last sample announced did not persist: junk when this sample is back at the
    // values taken before; a further change (fault reaction active for less than one period, then
    // fault) leaves the transient one untaken and waits for its own confirmation.
    if (waiting.waiting && !confirms && !changes) implausible();
    waiting.waiting = false;
    if (changes && !confirms && !first) {
      waiting = Unconfirmed{true, candidate.state, candidate.error_code};
      return;
    }
    // Against this TPDO's own last accepted sample: another TPDO answering the same SYNC may have
    // been taken since.
    Feedback last = feedback_;
    last.time = accepted_at_[number - 1];
    if (!first && !plausible(last, candidate)) {
      implausible();
      return;
    }
    accepted_at_[number - 1] = candidate.time;
    intake_.implausible_in_a_row = 0;
    const State previous_state = feedback_.state;
    const std::uint16_t previous_error = feedback_.error_code;
    candidate.updates = feedback_.updates + 1;
    feedback_ = candidate;
    if (feedback_.state != previous_state) on_state_change(previous_state, feedback_.state, now);
    if (feedback_.error_code != previous_error) on_error_code(previous_error, feedback_.error_code, now);
    return;
  }
}

void Cia402Drive::restart_intake() noexcept {
  tpdo_seen_.fill(false);
  unconfirmed_.fill(Unconfirmed{});
  intake_.implausible_in_a_row = 0;
}

void Cia402Drive::implausible() noexcept {
  ++intake_.implausible;
  ++intake_.implausible_in_a_row;
}

}  // namespace afsd::ds402
