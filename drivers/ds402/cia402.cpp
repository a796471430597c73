#include "drivers/ds402/cia402.hpp"

namespace afsd::ds402 {

const char* to_string(State state) {
  switch (state) {
    case State::kNotReadyToSwitchOn: return "not ready to switch on";
    case State::kSwitchOnDisabled: return "switch on disabled";
    case State::kReadyToSwitchOn: return "ready to switch on";
    case State::kSwitchedOn: return "switched on";
    case State::kOperationEnabled: return "operation enabled";
    case State::kQuickStopActive: return "quick stop active";
    case State::kFaultReactionActive: return "fault reaction active";
    case State::kFault: return "fault";
    case State::kUnknown: return "unknown";
  }
  return "unknown";
}

const char* to_string(Target target) {
  switch (target) {
    case Target::kSwitchOnDisabled: return "switch on disabled";
    case Target::kReadyToSwitchOn: return "ready to switch on";
    case Target::kSwitchedOn: return "switched on";
    case Target::kOperationEnabled: return "operation enabled";
    case Target::kQuickStop: return "quick stop";
  }
  return "unknown";
}

State decode_statusword(std::uint16_t sw) {
  switch (sw & 0x4F) {
    case 0x00: return State::kNotReadyToSwitchOn;
    case 0x40: return State::kSwitchOnDisabled;
    case 0x0F: return State::kFaultReactionActive;
    case 0x08: return State::kFault;
    default: break;
  }
  switch (sw & 0x6F) {
    case 0x21: return State::kReadyToSwitchOn;
    case 0x23: return State::kSwitchedOn;
    case 0x27: return State::kOperationEnabled;
    case 0x07: return State::kQuickStopActive;
    default: return State::kUnknown;
  }
}

std::uint16_t statusword::bits_of(State state) {
  switch (state) {
    case State::kNotReadyToSwitchOn: return 0x0000;
    case State::kSwitchOnDisabled: return 0x0040;
    case State::kReadyToSwitchOn: return 0x0021;
    case State::kSwitchedOn: return 0x0023 | kVoltageEnabled;
    case State::kOperationEnabled: return 0x0027 | kVoltageEnabled;
    case State::kQuickStopActive: return 0x0007 | kVoltageEnabled;
    case State::kFaultReactionActive: return 0x000F;
    case State::kFault: return 0x0008;
    case State::kUnknown: return 0x0000;
  }
  return 0;
}

namespace {
// Command decoding of CiA 402 table 26 (bits 0-3 and 7; x = don't care).
bool is_disable_voltage(std::uint16_t cw) { return (cw & 0x02) == 0; }      // x x 0 x
bool is_quick_stop(std::uint16_t cw) { return (cw & 0x06) == 0x02; }        // x 0 1 x
bool is_shutdown(std::uint16_t cw) { return (cw & 0x07) == 0x06; }          // x 1 1 0
bool is_switch_on(std::uint16_t cw) { return (cw & 0x0F) == 0x07; }         // 0 1 1 1
bool is_enable_operation(std::uint16_t cw) { return (cw & 0x0F) == 0x0F; }  // 1 1 1 1
}  // namespace

State slave_transition(State s, std::uint16_t previous_cw, std::uint16_t cw, bool fault_cleared) {
  const bool reset_edge = (cw & controlword::kFaultReset) && !(previous_cw & controlword::kFaultReset);
  switch (s) {
    case State::kFault: return reset_edge && fault_cleared ? State::kSwitchOnDisabled : State::kFault;
    case State::kFaultReactionActive:
    case State::kNotReadyToSwitchOn:
    case State::kUnknown: return s;
    default: break;
  }
  if (cw & controlword::kFaultReset) return s;  // bit 7 set outside fault: no other command acts
  switch (s) {
    case State::kSwitchOnDisabled: return is_shutdown(cw) ? State::kReadyToSwitchOn : s;
    case State::kReadyToSwitchOn:
      if (is_disable_voltage(cw) || is_quick_stop(cw)) return State::kSwitchOnDisabled;
      if (is_switch_on(cw) || is_enable_operation(cw)) return State::kSwitchedOn;
      return s;
    case State::kSwitchedOn:
      if (is_disable_voltage(cw) || is_quick_stop(cw)) return State::kSwitchOnDisabled;
      if (is_shutdown(cw)) return State::kReadyToSwitchOn;
      if (is_enable_operation(cw)) return State::kOperationEnabled;
      return s;
    case State::kOperationEnabled:
      if (is_disable_voltage(cw)) return State::kSwitchOnDisabled;
      if (is_quick_stop(cw)) return State::kQuickStopActive;
      if (is_shutdown(cw)) return State::kReadyToSwitchOn;
      if (is_switch_on(cw)) return State::kSwitchedOn;
      return s;
    case State::kQuickStopActive: return is_disable_voltage(cw) ? State::kSwitchOnDisabled : s;
    default: return s;
  }
}

std::uint16_t Stepper::controlword(State state) {
  using namespace controlword;
  if (reset_phase_ != ResetPhase::kNone) {
    if (state != State::kFault && state != State::kFaultReactionActive) {
      reset_phase_ = ResetPhase::kNone;  // out of fault (or never in it): carry on to the target
    } else if (reset_phase_ == ResetPhase::kLow) {
      reset_phase_ = ResetPhase::kHigh;
      return kDisableVoltage;
    } else {
      reset_phase_ = ResetPhase::kHeld;
      return kFaultReset;
    }
  }
  switch (state) {
    case State::kFault:
    case State::kFaultReactionActive:
    case State::kNotReadyToSwitchOn:
    case State::kUnknown: return kDisableVoltage;
    case State::kSwitchOnDisabled:
      return target_ == Target::kSwitchOnDisabled || target_ == Target::kQuickStop ? kDisableVoltage : kShutdown;
    case State::kReadyToSwitchOn:
      switch (target_) {
        case Target::kSwitchOnDisabled: return kDisableVoltage;
        case Target::kQuickStop: return kQuickStop;
        case Target::kReadyToSwitchOn: return kShutdown;
        default: return kSwitchOn;
      }
    case State::kSwitchedOn:
      switch (target_) {
        case Target::kSwitchOnDisabled: return kDisableVoltage;
        case Target::kQuickStop: return kQuickStop;
        case Target::kReadyToSwitchOn: return kShutdown;
        case Target::kSwitchedOn: return kSwitchOn;
        case Target::kOperationEnabled: return kEnableOperation;
      }
      return kSwitchOn;
    case State::kOperationEnabled:
      switch (target_) {
        case Target::kSwitchOnDisabled: return kDisableVoltage;
        case Target::kQuickStop: return kQuickStop;
        case Target::kReadyToSwitchOn: return kShutdown;
        case Target::kSwitchedOn: return kSwitchOn;
        case Target::kOperationEnabled: return kEnableOperation;
      }
      return kEnableOperation;
    case State::kQuickStopActive: return target_ == Target::kQuickStop ? kQuickStop : kDisableVoltage;
  }
  return kDisableVoltage;
}

}  // namespace afsd::ds402
