// Plain samples the daemon fills and the DDS bridge publishes (and the commands it receives). They
// mirror the idl/ types field for field, but are trivially copyable, fixed-size and free of Fast DDS
// headers, so the real-time loop can fill them on the stack and hand them over without allocating.
// Enum values equal the IDL enums' (checked at compile time in convert.cpp).
#pragma once

#include <algorithm>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string_view>

#include "daemon/control/control_policy.hpp"

namespace afsd::dds {

// A bounded, NUL-terminated string; text beyond N characters is cut (the IDL bound is the same N).
template <std::size_t N>
struct FixedText {
  char data[N + 1] = {};

  void set(std::string_view text) noexcept {
    const std::size_t n = std::min(text.size(), N);
    if (n > 0) std::memcpy(data, text.data(), n);  // an empty view may carry a null pointer
    data[n] = '\0';
  }
  // printf into the text, cut at N characters like set(); no buffer of the caller's, no allocation.
  [[gnu::format(printf, 2, 3)]] void format(const char* format, ...) noexcept {
    va_list args;
    va_start(args, format);
    vformat(format, args);
    va_end(args);
  }
  void vformat(const char* format, va_list args) noexcept {
    if (std::vsnprintf(data, sizeof data, format, args) < 0) data[0] = '\0';
  }
  std::string_view view() const noexcept { return {data, std::strlen(data)}; }
};

// The policy's clamp reasons go on the wire as they are (idl/common.idl lists them in this order).
using ClampReason = control::ClampReason;
using control::to_string;
enum class Cia402State : std::uint8_t {
  kUnknown,
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault
};
enum class DriveRole : std::uint8_t { kScrew, kTraverse };
enum class AlarmSeverity : std::uint8_t { kInfo, kWarning, kError, kCritical };
enum class BusState : std::uint8_t { kUnknown, kErrorActive, kErrorWarning, kErrorPassive, kBusOff, kSimulated };
enum class TargetMode : std::uint8_t { kNone, kOmega, kMfr };
enum class Lifecycle : std::uint8_t { kBooting, kEnabling, kRunning, kSafeStop, kStopping, kStopped, kFailed };
enum class CommandKind : std::uint8_t {
  kEnable,
  kDisable,
  kSet,
  kSetGap,
  kSetPowder,
  kClearJam,
  kAckAlarm,
  kDump,
  kSdoRead,
  kSdoWrite,
  kNmtReset
};
enum class SdoType : std::uint8_t { kNone, kU8, kU16, kU32, kI8, kI16, kI32 };

// Lower-case names without prefix ("jam_margin", "operation_enabled"), as afsd-monitor prints them.
// Out-of-range values (a newer peer) give "unknown".
const char* to_string(Cia402State v) noexcept;
const char* to_string(DriveRole v) noexcept;
const char* to_string(AlarmSeverity v) noexcept;
const char* to_string(BusState v) noexcept;
const char* to_string(TargetMode v) noexcept;
const char* to_string(Lifecycle v) noexcept;
const char* to_string(CommandKind v) noexcept;
const char* to_string(SdoType v) noexcept;  // "u8" ... "i32", "none"

// Bytes of a value of `type` (0 for kNone), and the range it holds.
std::uint8_t sdo_size(SdoType type) noexcept;
std::int64_t sdo_min(SdoType type) noexcept;
std::int64_t sdo_max(SdoType type) noexcept;
// `raw` (the object's bytes, little-endian) as `type` reads it: sign-extended for the signed types;
// kNone: unsigned.
std::int64_t sdo_decode(SdoType type, std::uint32_t raw) noexcept;

// Samples with time_unix_ns == 0 are stamped by the bridge when it publishes them.
struct DriveStateSample {
  std::uint16_t node_id = 0;
  DriveRole role = DriveRole::kScrew;
  Cia402State cia402_state = Cia402State::kUnknown;
  std::uint16_t statusword = 0;
  double velocity_rpm = 0.0;
  double velocity_target_rpm = 0.0;
  double torque_percent = 0.0;
  std::uint16_t error_code = 0;
  FixedText<16> alarm_name;
  bool heartbeat_ok = false;
  std::uint64_t time_unix_ns = 0;
};

struct SetpointSample {
  std::uint64_t cycle = 0;
  bool enabled = false;
  Lifecycle lifecycle = Lifecycle::kBooting;
  TargetMode target_mode = TargetMode::kNone;
  double omega_asked_rpm = 0.0;
  double omega_cmd_rpm = 0.0;
  double omega_measured_rpm = 0.0;
  double omega_limit_rpm = 0.0;
  double u_asked_mm_s = 0.0;
  double u_cmd_mm_s = 0.0;
  double u_measured_mm_s = 0.0;
  double mfr_target_g_s = 0.0;
  double gap_mm = 0.0;
  ClampReason clamp_reason = ClampReason::kNone;
  std::uint64_t time_unix_ns = 0;
};

struct PredictionSample {
  double u_basis_mm_s = 0.0;
  double omega_basis_rpm = 0.0;
  double gap_mm = 0.0;
  FixedText<32> powder_name;
  double rf = 0.0;
  double rf_crit = 0.0;
  double omega_jam_rpm = 0.0;
  double omega_knee_rpm = 0.0;
  double mfr_g_s = 0.0;
  double nmfr_mm_s = 0.0;
  double margin = 0.0;
  bool jam_predicted = false;
  std::uint32_t model_version = 0;
  double phi_gap = 0.0;
  double phi_screw_eta = 0.0;
  bool phi_gap_fitted = false;
  std::uint32_t phi_gap_points = 0;
  double phi_gap_std_error = std::numeric_limits<double>::quiet_NaN();
  bool phi_screw_eta_fitted = false;
  std::uint32_t phi_screw_eta_points = 0;
  double phi_screw_eta_std_error = std::numeric_limits<double>::quiet_NaN();
  double rf_crit_dem = std::numeric_limits<double>::quiet_NaN();  // NaN: none
  double deposited_g_per_mm = 0.0;
  double deposited_g = 0.0;
  double travel_mm = 0.0;
  std::uint64_t time_unix_ns = 0;
};

struct DemResultSample {
  std::uint64_t case_id = 0;
  std::uint64_t request_id = 0;
  FixedText<64> worker_name;
  FixedText<32> powder_name;
  double u_mm_s = 0.0;
  double omega_rpm = 0.0;
  double gap_mm = 0.0;
  double mfr_g_s = 0.0;
  double nmfr_mm_s = 0.0;
  double phi_cell1_mean = 0.0;
  double phi_cell1_min = 0.0;
  double phi_cell1_max = 0.0;
  double phi_cell2_mean = 0.0;
  double phi_cell2_free_mean = 0.0;
  double base_force_ratio_mean = 0.0;
  double base_force_ratio_max = 0.0;
  double base_force_n_mean = 0.0;
  double screw_torque_n_m_mean = 0.0;
  double loaded_particles_mean = 0.0;
  double mfr_eq12_g_s = 0.0;
  bool jammed = false;
  bool steady = false;
  double averaged_from_s = 0.0;
  double averaged_to_s = 0.0;
  std::uint32_t particles = 0;
  std::uint64_t steps = 0;
  double wall_s = 0.0;
  std::uint64_t time_unix_ns = 0;
};

struct AlarmSample {
  std::uint64_t alarm_id = 0;  // per daemon run, increasing
  AlarmSeverity severity = AlarmSeverity::kInfo;
  std::uint32_t code = 0;
  FixedText<32> source;
  FixedText<48> field;
  FixedText<192> message;
  bool active = true;
  std::uint64_t time_unix_ns = 0;
};

// What a drive answered at its last boot (0x1018, 0x1008).
struct DriveIdentitySample {
  std::uint16_t node_id = 0;
  DriveRole role = DriveRole::kScrew;
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
  std::uint32_t revision = 0;
  std::uint32_t serial_number = 0;
  FixedText<48> device_name;
  std::uint64_t time_unix_ns = 0;
};

struct LoopHealthSample {
  double period_us = 0.0;
  double wake_latency_min_us = 0.0;
  double wake_latency_mean_us = 0.0;
  double wake_latency_p99_us = 0.0;
  double wake_latency_max_us = 0.0;
  double read_mean_us = 0.0;
  double read_max_us = 0.0;
  double update_mean_us = 0.0;
  double update_max_us = 0.0;
  double write_mean_us = 0.0;
  double write_max_us = 0.0;
  std::uint64_t overruns = 0;
  std::uint64_t cycles = 0;
  BusState bus_state = BusState::kUnknown;
  bool error_counters_known = false;
  std::uint16_t tx_error_count = 0;
  std::uint16_t rx_error_count = 0;
  std::uint64_t bus_off_restarts = 0;
  FixedText<16> sched_policy;
  std::int32_t sched_priority = 0;
  bool memory_locked = false;
  std::uint64_t pdo_length_errors = 0;
  std::uint64_t implausible_samples = 0;
  std::uint64_t emcy_junk = 0;
  std::uint64_t time_unix_ns = 0;  // dds_dropped_samples is filled in by the bridge
};

struct ConfigurationSample {
  FixedText<256> config_file;
  FixedText<32> powder_name;
  double powder_density_kg_m3 = 0.0;
  double powder_d50_mm = 0.0;
  double rf_crit = 0.0;
  double funnel_inner_diameter_mm = 0.0;
  double blade_diameter_mm = 0.0;
  double shaft_diameter_mm = 0.0;
  double pitch_mm = 0.0;
  double blade_thickness_mm = 0.0;
  double gap_mm = 0.0;
  double jam_margin_fraction = 0.0;
  double omega_max_rpm = 0.0;
  double u_max_mm_s = 0.0;
  double omega_ramp_rpm_s = 0.0;
  double loop_rate_hz = 0.0;
  double telemetry_rate_hz = 0.0;
  FixedText<32> can_interface;
  std::uint16_t screw_node_id = 0;
  std::uint16_t traverse_node_id = 0;
  std::uint64_t time_unix_ns = 0;
};

// A command as received: not validated. The daemon checks every field before acting on it.
struct CommandSample {
  std::uint64_t command_id = 0;
  FixedText<64> sender;  // as the sender names itself
  // The DDS identity of the writer that sent it (its GUID, from the sample's info), filled in by the
  // bridge on receipt: what the event log records beside the self-declared sender.
  FixedText<48> sender_guid;
  CommandKind kind = CommandKind::kDisable;
  TargetMode target_mode = TargetMode::kNone;
  double omega_target_rpm = 0.0;
  double mfr_target_g_s = 0.0;
  bool u_target_given = false;
  double u_target_mm_s = 0.0;
  double gap_mm = 0.0;
  FixedText<32> powder_name;
  std::uint32_t alarm_code = 0;
  std::uint16_t node_id = 0;
  std::uint16_t sdo_index = 0;
  std::uint8_t sdo_sub = 0;
  SdoType sdo_type = SdoType::kNone;
  std::int64_t sdo_value = 0;
  std::uint64_t time_unix_ns = 0;
};

// A peer built from newer IDL may send kinds or modes this build does not know; they arrive as
// out-of-range enum values (saturated at 255), and the daemon must reject them.
constexpr bool is_known(CommandKind v) noexcept { return v <= CommandKind::kNmtReset; }
constexpr bool is_known(SdoType v) noexcept { return v <= SdoType::kI32; }
constexpr bool is_known(TargetMode v) noexcept { return v <= TargetMode::kMfr; }

struct CommandReplySample {
  std::uint64_t command_id = 0;
  FixedText<64> sender;
  bool accepted = false;
  FixedText<48> field;
  FixedText<192> reason;
  std::uint32_t sdo_abort_code = 0;
  std::uint32_t sdo_raw = 0;
  std::int64_t sdo_value = 0;
  std::uint32_t sdo_size = 0;
  FixedText<64> sdo_text;
  std::uint64_t time_unix_ns = 0;
};

// Fills a reply to `command` (copies id and sender).
inline CommandReplySample make_reply(const CommandSample& command, bool accepted, std::string_view field = {},
                                     std::string_view reason = {}) noexcept {
  CommandReplySample reply;
  reply.command_id = command.command_id;
  reply.sender = command.sender;
  reply.accepted = accepted;
  reply.field.set(field);
  reply.reason.set(reason);
  return reply;
}

}  // namespace afsd::dds
