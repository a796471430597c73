// CiA 402 (drives and motion control) power state machine: statusword decoding, the controlword
// commands, and the master-side stepper that walks a drive from any state to the requested one.
// Pure logic, no I/O; the simulated drives use the same definitions from the slave side.
#pragma once

#include <cstdint>

namespace afsd::ds402 {

// Objects of the profile this stack uses.
namespace object {
inline constexpr std::uint16_t kAbortConnectionOption = 0x6007;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kTorqueActual = 0x6077;
inline constexpr std::uint16_t kProfileAcceleration = 0x6083;
inline constexpr std::uint16_t kProfileDeceleration = 0x6084;
inline constexpr std::uint16_t kQuickStopDeceleration = 0x6085;
inline constexpr std::uint16_t kTargetVelocity = 0x60FF;
}  // namespace object

inline constexpr std::int8_t kProfileVelocityMode = 3;

// 0x6007 abort connection option code (INT16): what the drive does by itself when its connection
// to the master is lost (a consumer heartbeat timeout, CiA 301 0x1016). Values of CiA 402
// (IEC 61800-7-201); maxon's EPOS4 firmware specification and Elmo's CiA 402 implementation list
// the same: 0 no action, 1 fault signal (malfunction), 2 disable voltage, 3 quick stop.
namespace abort_connection {
inline constexpr std::int16_t kNoAction = 0;
inline constexpr std::int16_t kFault = 1;
inline constexpr std::int16_t kDisableVoltage = 2;
inline constexpr std::int16_t kQuickStop = 3;
}  // namespace abort_connection

enum class State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  // a statusword matching no state (or none received yet)
};
const char* to_string(State state);

// Statusword -> state by the masks of CiA 402 (0x4F for the states without the quick-stop bit).
State decode_statusword(std::uint16_t statusword);

namespace statusword {
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  // 0: a quick stop is in progress
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kTargetReached = 1u << 10;
inline constexpr std::uint16_t kInternalLimit = 1u << 11;
// The state bits of each state, as a slave reports them (bit 5 set where the state has it).
std::uint16_t bits_of(State state);
}  // namespace statusword

namespace controlword {
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kFaultReset = 0x0080;  // acts on the rising edge only
}  // namespace controlword

// The slave side: the state a controlword moves a drive to from `current` (CiA 402 transitions
// 2-12 and 15; 16 "quick stop -> operation enabled" is not offered). Fault reset needs the rising
// edge of bit 7, so the previous controlword is an input. Fault and fault reaction only leave by
// fault reset; `fault_cleared` says whether the fault's cause is gone.
State slave_transition(State current, std::uint16_t previous_controlword, std::uint16_t controlword,
                       bool fault_cleared);

// What the master wants the drive to be in.
enum class Target : std::uint8_t { kSwitchOnDisabled, kReadyToSwitchOn, kSwitchedOn, kOperationEnabled, kQuickStop };
const char* to_string(Target target);

// The master side, one controlword per SYNC cycle. A fault reset request produces bit 7 low for
// one cycle, then high until the drive leaves Fault (the rising edge the drive acts on); after that
// the stepper continues towards the target. A drive in Fault stays there until fault_reset().
// A request while the edge is under way leaves it alone (one repeated every cycle, as the jam
// supervisor's, restarted it at "low" each time, so bit 7 never rose); one after the high has gone
// out starts a new edge (a drive that stayed in Fault gets another try).
class Stepper {
 public:
  void request(Target target) { target_ = target; }
  void request_fault_reset() {
    if (reset_phase_ == ResetPhase::kNone || reset_phase_ == ResetPhase::kHeld) reset_phase_ = ResetPhase::kLow;
  }
  Target target() const { return target_; }
  bool fault_reset_pending() const { return reset_phase_ != ResetPhase::kNone; }
  // The controlword to send now for a drive reporting `state`.
  std::uint16_t controlword(State state);

 private:
  enum class ResetPhase : std::uint8_t { kNone, kLow, kHigh, kHeld };  // kHeld: the high has gone out
  Target target_ = Target::kSwitchOnDisabled;
  ResetPhase reset_phase_ = ResetPhase::kNone;
};

}  // namespace afsd::ds402
