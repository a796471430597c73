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
constexpr std::array<const char*, 8> kCommandNames{"enable",     "disable",   "set",       "set_gap",
                                                   "set_powder", "clear_jam", "ack_alarm", "dump"};

}  // namespace

const char* to_string(Cia402State v) noexcept { return name_of(v, kCia402Names); }
const char* to_string(DriveRole v) noexcept { return name_of(v, kRoleNames); }
const char* to_string(AlarmSeverity v) noexcept { return name_of(v, kSeverityNames); }
const char* to_string(BusState v) noexcept { return name_of(v, kBusNames); }
const char* to_string(TargetMode v) noexcept { return name_of(v, kTargetNames); }
const char* to_string(CommandKind v) noexcept { return name_of(v, kCommandNames); }

}  // namespace afsd::dds
