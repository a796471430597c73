#include "dds/samples.hpp"

#include <array>

namespace afsd::dds {

namespace {

template <typename Enum, std::size_t N>
const char* name_of(Enum v, const std::array<const char*, N>& names) noexcept {
  const auto index = static_cast<std::size_t>(v);
  return index < N ? names[index] : "unknown";
}

constexpr std::array<const char*, 9> kCia402Names{
    "unknown",     "not_ready_to_switch_on", "switch_on_disabled", "ready_to_switch_on",
    "switched_on", "operation_enabled",      "quick_stop_active",  "fault_reaction_active",
    "fault"};
constexpr std::array<const char*, 2> kRoleNames{"screw", "traverse"};
constexpr std::array<const char*, 4> kSeverityNames{"info", "warning", "error", "critical"};
constexpr std::array<const char*, 6> kBusNames{"unknown",       "error_active", "error_warning",
                                               "error_passive", "bus_off",      "simulated"};
constexpr std::array<const char*, 3> kTargetNames{"none", "omega", "mfr"};
constexpr std::array<const char*, 7> kLifecycleNames{"booting",  "enabling", "running", "safe_stop",
                                                     "stopping", "stopped",  "failed"};
constexpr std::array<const char*, 11> kCommandNames{"enable",     "disable",   "set",       "set_gap",
                                                    "set_powder", "clear_jam", "ack_alarm", "dump",
                                                    "sdo_read",   "sdo_write", "nmt_reset"};
constexpr std::array<const char*, 7> kSdoTypeNames{"none", "u8", "u16", "u32", "i8", "i16", "i32"};

}  // namespace

const char* to_string(Cia402State v) noexcept { return name_of(v, kCia402Names); }
const char* to_string(DriveRole v) noexcept { return name_of(v, kRoleNames); }
const char* to_string(AlarmSeverity v) noexcept { return name_of(v, kSeverityNames); }
const char* to_string(BusState v) noexcept { return name_of(v, kBusNames); }
const char* to_string(TargetMode v) noexcept { return name_of(v, kTargetNames); }
const char* to_string(Lifecycle v) noexcept { return name_of(v, kLifecycleNames); }
const char* to_string(CommandKind v) noexcept { return name_of(v, kCommandNames); }
const char* to_string(SdoType v) noexcept { return name_of(v, kSdoTypeNames); }

std::uint8_t sdo_size(SdoType type) noexcept {
  switch (type) {
    case SdoType::kU8:
    case SdoType::kI8: return 1;
    case SdoType::kU16:
    case SdoType::kI16: return 2;
    case SdoType::kU32:
    case SdoType::kI32: return 4;
    case SdoType::kNone: break;
  }
  return 0;
}

namespace {
bool is_signed(SdoType type) { return type == SdoType::kI8 || type == SdoType::kI16 || type == SdoType::kI32; }
}  // namespace

std::int64_t sdo_min(SdoType type) noexcept {
  return is_signed(type) ? -(std::int64_t{1} << (8 * sdo_size(type) - 1)) : 0;
}

std::int64_t sdo_max(SdoType type) noexcept {
  if (type == SdoType::kNone) return 0xFFFFFFFFLL;
  const int bits = 8 * sdo_size(type) - (is_signed(type) ? 1 : 0);
  return (std::int64_t{1} << bits) - 1;
}

std::int64_t sdo_decode(SdoType type, std::uint32_t raw) noexcept {
  const std::uint8_t size = sdo_size(type);
  if (size == 0) return raw;
  const std::uint32_t mask = size == 4 ? 0xFFFFFFFFu : (1u << (8 * size)) - 1u;
  const std::uint32_t value = raw & mask;
  if (!is_signed(type)) return value;
  const std::uint32_t sign = 1u << (8 * size - 1);
  return static_cast<std::int64_t>(value ^ sign) - static_cast<std::int64_t>(sign);
}

}  // namespace afsd::dds
