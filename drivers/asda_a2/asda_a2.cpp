#include "drivers/asda_a2/asda_a2.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

namespace afsd::asda_a2 {

namespace {

constexpr std::array<Alarm, 8> kAlarms{{
    {"AL001", 0x2310, "overcurrent", false},
    {"AL006", 0x3230, "overload", true},
    {"AL007", 0x8400, "overspeed", false},
    {"AL009", 0x8611, "excessive deviation", false},
    {"AL013", 0x5441, "emergency stop", false},
    {"AL023", 0x3231, "early overload warning", true},
    {"AL180", 0x8130, "node guarding or heartbeat error", false},
    // AL3E1..AL3E5 all report 0x6200, so one code cannot tell them apart.
    {"AL3E1..AL3E5", 0x6200, "CANopen SYNC fault", false},
}};

}  // namespace

ParameterParse parse_parameter(std::string_view text) {
  ParameterParse out;
  if (text.empty() || (text[0] != 'P' && text[0] != 'p')) return out;
  const auto dash = text.find('-');
  const std::string_view group = text.substr(1, dash == std::string_view::npos ? std::string_view::npos : dash - 1);
  const std::string_view number = dash == std::string_view::npos ? std::string_view{} : text.substr(dash + 1);
  auto decimal = [](std::string_view digits, unsigned max, unsigned& value) {
    if (digits.empty() || digits.size() > 2) return false;
    value = 0;
    for (char c : digits) {
      if (c < '0' || c > '9') return false;
      value = value * 10 + static_cast<unsigned>(c - '0');
    }
    return value <= max;
  };
  unsigned g = 0;
  unsigned n = 0;
  if (!decimal(group, kParameterGroupMax, g) || !decimal(number, kParameterNumberMax, n)) {
    // appended, not added: GCC 12's -Wrestrict misreads a chain of std::string + on a literal.
    out.error.append("'").append(text).append("' is not an ASD-A2 parameter; allowed Px-yy with group x 0 .. ");
    out.error.append(std::to_string(kParameterGroupMax)).append(" and number yy 00 .. ");
    out.error.append(std::to_string(kParameterNumberMax)).append(" (P1-01)");
    return out;
  }
  out.index = parameter_index(g, n);
  return out;
}

int baud_code(long bitrate_kbit_s) {
  switch (bitrate_kbit_s) {
    case 1000: return 4;
    case 750: return 3;
    case 500: return 2;
    case 250: return 1;
    case 125: return 0;
    default: return -1;
  }
}

std::span<const Alarm> alarm_table() { return kAlarms; }

const Alarm* find_alarm(std::uint16_t code) {
  for (const Alarm& a : kAlarms) {
    if (a.code == code) return &a;
  }
  return nullptr;
}

bool sends_emcy_code(std::uint16_t code) {
  return code == 0 || find_alarm(code) != nullptr || (code >> 8) == 0x81 || (code >> 8) == 0x82;
}

std::int32_t output_rpm_to_units(const Profile& p, double output_rpm) {
  return static_cast<std::int32_t>(std::lround(output_rpm * p.gear_ratio / p.velocity_unit_rpm));
}
double units_to_output_rpm(const Profile& p, std::int32_t units) { return units * p.velocity_unit_rpm / p.gear_ratio; }
double output_rpm_to_mm_s(const Profile& p, double output_rpm) { return output_rpm / 60.0 * p.lead_mm_per_rev; }
double mm_s_to_output_rpm(const Profile& p, double speed_mm_s) {
  return p.lead_mm_per_rev > 0.0 ? speed_mm_s / p.lead_mm_per_rev * 60.0 : 0.0;
}
double units_to_torque_percent(const Profile& p, std::int16_t units) { return units * p.torque_unit_percent; }

ds402::Cia402Layout pdo_layout(const Profile& profile) {
  using canopen::PdoDirection;
  using canopen::PdoMapping;
  namespace obj = ds402::object;
  ds402::Cia402Layout layout;
  PdoMapping rpdo1{PdoDirection::kReceive, 1, canopen::kSyncEveryCycle, {}, 0, true};
  rpdo1.add(obj::kControlword, 0, 16);
  rpdo1.add(obj::kTargetVelocity, 0, 32);
  layout.rpdos.push_back(rpdo1);
  for (std::uint8_t n = 2; n <= 4; ++n)
    layout.rpdos.push_back({PdoDirection::kReceive, n, canopen::kSyncEveryCycle, {}, 0, false});
  PdoMapping tpdo1{PdoDirection::kTransmit, 1, canopen::kSyncEveryCycle, {}, 0, true};
  tpdo1.add(obj::kStatusword, 0, 16);
  tpdo1.add(obj::kVelocityActual, 0, 32);
  PdoMapping tpdo2{PdoDirection::kTransmit, 2, canopen::kSyncEveryCycle, {}, 0, true};
  tpdo2.add(obj::kTorqueActual, 0, 16);
  tpdo2.add(obj::kErrorCode, 0, 16);
  tpdo2.add(obj::kModesOfOperationDisplay, 0, 8);
  layout.tpdos.push_back(tpdo1);
  layout.tpdos.push_back(tpdo2);
  for (std::uint8_t n = 3; n <= 4; ++n)
    layout.tpdos.push_back({PdoDirection::kTransmit, n, canopen::kSyncEveryCycle, {}, 0, false});
  layout.extra_boot_writes.push_back({obj::kProfileAcceleration, 0, profile.profile_acceleration, 4});
  layout.extra_boot_writes.push_back({obj::kProfileDeceleration, 0, profile.profile_deceleration, 4});
  if (profile.quick_stop_on_lost_master) {
    layout.extra_boot_writes.push_back(
        {obj::kAbortConnectionOption, 0, static_cast<std::uint32_t>(ds402::abort_connection::kQuickStop), 2, true});
  }
  return layout;
}

AsdaA2Drive::AsdaA2Drive(canopen::NodeId node, const Profile& profile)
    : Cia402Drive(node, pdo_layout(profile)), profile_(profile) {}

bool AsdaA2Drive::plausible(const ds402::Feedback& last, const ds402::Feedback& candidate) const noexcept {
  const Plausibility& limits = profile_.plausibility;
  const double dt_s =
      std::max(std::chrono::duration<double>(candidate.time - last.time).count(), limits.sample_period_s);
  const double speed_rpm = units_to_output_rpm(profile_, candidate.velocity_actual);
  const double last_speed_rpm = units_to_output_rpm(profile_, last.velocity_actual);
  if (std::abs(speed_rpm) > limits.speed_max_output_rpm) return false;
  const bool slowing = std::abs(speed_rpm) <= std::abs(last_speed_rpm) && speed_rpm * last_speed_rpm >= 0.0;
  const double speed_unit_rpm = units_to_output_rpm(profile_, 1);
  if (!slowing && std::abs(speed_rpm - last_speed_rpm) > limits.acceleration_max_output_rpm_s * dt_s + speed_unit_rpm)
    return false;
  const double torque_percent = units_to_torque_percent(profile_, candidate.torque_actual);
  const double last_torque_percent = units_to_torque_percent(profile_, last.torque_actual);
  if (std::abs(torque_percent) > limits.torque_max_percent) return false;
  // Written as "not beyond", so an unlimited rate over no time (infinity times 0) rejects nothing.
  return !(std::abs(torque_percent - last_torque_percent) >
           limits.torque_slew_max_percent_s * dt_s + profile_.torque_unit_percent);
}

}  // namespace afsd::asda_a2
