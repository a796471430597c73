// Jam detection and the paper's clearing manoeuvre (section 3.1.1: "rotating the screw clockwise and
// then anti-clockwise after re-starting its servo motor" destroys the jammed structure).
//
// Detection: screw torque above a level for a hold time, or rising faster than a slope over a
// window, or the drive's overload alarm (AL006 / AL023) as it comes: 0x603F keeps naming the
// overload until the drive's fault is reset, so only its rising edge is a jam (a lock-out the
// operator clears must not find the same overload again); a drive left in Fault with an overload
// already acted on is reset while monitoring, and its next overload is a new jam. Then: stop the screw
// (fault-reset the drive if it tripped), reverse, forward, and resume at a reduced speed. After max_tries jams without
// a clean interval in between, a safe stop that waits for the operator's clear-jam. Only the overload is reset: any
// other drive fault while clearing is no jam and locks out too (the loop safe-stops on it). Pure state machine on
// fixed-size state: no allocation, no I/O.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace afsd::control {

// The state machine's settings; the daemon fills them from the config's jam section
// (daemon/loop_parameters.cpp), as it fills ControlLimits.
struct JamParameters {
  double torque_limit_percent = 80.0;     // of rated torque
  double torque_hold_ms = 100.0;          // level above the limit this long means a jam
  double torque_slope_percent_s = 800.0;  // or rising faster than this ...
  double slope_window_ms = 50.0;          // ... over this window
  double stopped_omega_rpm = 0.5;         // |omega| below this: the screw has stopped
  double stop_timeout_ms = 2000.0;        // the screw must stop within this after a jam
  double reverse_rpm = 30.0;
  double reverse_angle_deg = 360.0;  // backwards by this angle
  double forward_rpm = 30.0;
  double forward_angle_deg = 360.0;
  double resume_factor = 0.7;      // resume at this share of the speed at the jam
  double clean_interval_s = 10.0;  // feeding this long without a jam resets the try count
  long max_tries = 3;
};

enum class JamPhase : std::uint8_t {
  kMonitoring,  // feeding; watching torque and alarms
  kStopping,    // screw to zero, drive fault reset when tripped
  kReversing,   // turning backwards by reverse_angle_deg
  kForwarding,  // turning forwards by forward_angle_deg
  kLockedOut,   // too many tries: safe stop until the operator clears the jam
};

const char* to_string(JamPhase phase);

// What happened this cycle (for alarms).
enum class JamEvent : std::uint8_t { kNone, kDetected, kCleared, kLockedOut, kOperatorCleared };

struct JamInputs {
  double screw_torque_percent = 0.0;
  double screw_omega_rpm = 0.0;  // measured
  double omega_cmd_rpm = 0.0;    // the last command while monitoring (speed at the jam)
  bool overload_alarm = false;   // the drive reports AL006 / AL023 in 0x603F (a level, until reset)
  bool drive_faulted = false;    // the screw drive is in CiA 402 Fault
  bool feeding = false;          // enabled and the screw asked to turn
};

struct JamOutputs {
  JamPhase phase = JamPhase::kMonitoring;
  JamEvent event = JamEvent::kNone;
  bool screw_owned = false;          // the supervisor commands the screw this cycle
  double screw_omega_rpm = 0.0;      // that command
  bool request_fault_reset = false;  // ask the drive layer for a fault reset (rising edge of bit 7)
  bool safe_stop = false;            // locked out
  double omega_cap_rpm = 1e300;      // speed cap after resuming
  int tries = 0;                     // jams since the last clean interval
  const char* cause = "";            // why the last jam was declared
};

class JamSupervisor {
 public:
  explicit JamSupervisor(const JamParameters& parameters) : parameters_(parameters) {}

  JamOutputs update(const JamInputs& in, double dt_s);

  // The loop has left control (a safe stop) in the middle of a clearing manoeuvre: the jam was not
  // cleared, so lock out; the operator's clear-jam, not the next enable, decides whether the screw
  // turns again. No change while monitoring or locked out (event kNone then).
  JamOutputs interrupt(const char* cause);

  // The operator's clear-jam: leaves lock-out and drops the speed cap.
  void operator_clear();

 private:
  static constexpr std::size_t kHistory = 1024;  // torque samples for the slope window (>= 1 s at 1 kHz)

  JamOutputs output(JamEvent event) const;
  JamOutputs lock_out(const char* cause);
  // Stopping, reversing or forwarding: the manoeuvre owns the screw.
  bool clearing() const {
    return phase_ == JamPhase::kStopping || phase_ == JamPhase::kReversing || phase_ == JamPhase::kForwarding;
  }
  void declare_jam(const JamInputs& in, const char* cause);

  JamParameters parameters_;
  JamPhase phase_ = JamPhase::kMonitoring;
  double above_limit_s_ = 0.0;
  double rising_s_ = 0.0;  // how long the torque has kept rising faster than the slope limit
  double phase_time_s_ = 0.0;
  double angle_deg_ = 0.0;
  double feeding_clean_s_ = 0.0;
  double omega_cap_rpm_ = 1e300;
  double omega_at_jam_rpm_ = 0.0;
  int tries_ = 0;
  bool overload_before_ = false;  // overload_alarm in the previous update, in any phase
  const char* cause_ = "";
  std::array<double, kHistory> torque_history_{};
  std::array<double, kHistory> time_history_{};
  std::size_t history_head_ = 0;
  std::size_t history_count_ = 0;
  double time_s_ = 0.0;
};

}  // namespace afsd::control
