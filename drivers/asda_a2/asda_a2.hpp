// The Delta ASD-A2 servo drive as a CANopen slave (ASD-A2-M in CANopen mode, P1-01 = 0x0C):
// parameter-to-object mapping, unit conversions, the PDO layout this master configures, and the
// alarm table (0x603F / EMCY codes). docs/architecture.md section 6 says what is known; whatever it
// marks unconfirmed is a Profile field with the documented default, set from the config file.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "drivers/ds402/cia402_drive.hpp"

namespace afsd::asda_a2 {

// Pg-nn is object 0x2000 + (g << 8) + nn, sub-index 0, nn the decimal parameter number written in
// hex (P3-00 = 0x2300, P1-45 = 0x212D; Delta, docs/architecture.md section 6.3).
constexpr std::uint16_t parameter_index(unsigned group, unsigned number) {
  return static_cast<std::uint16_t>(0x2000u + (group << 8) + number);
}
inline constexpr unsigned kParameterGroupMax = 7;    // P0 (monitor) .. P7 (PR paths)
inline constexpr unsigned kParameterNumberMax = 99;  // two decimal digits

// Delta's notation "P1-01" (or "p1-01", "P1-1") as its object. Empty with `error` set (naming the
// allowed range) when `text` starts with P but is not a parameter; empty with no error when it does
// not start with P at all (another notation).
struct ParameterParse {
  std::optional<std::uint16_t> index;
  std::string error;
};
ParameterParse parse_parameter(std::string_view text);
namespace parameter {
inline constexpr std::uint16_t kControlMode = parameter_index(1, 1);  // P1-01, 0x0C = CANopen
inline constexpr std::uint16_t kNodeId = parameter_index(3, 0);       // P3-00
inline constexpr std::uint16_t kBaudRate = parameter_index(3, 1);     // P3-01
inline constexpr std::uint16_t kCanopenModeValue = 0x0C;
}  // namespace parameter

// The identity an ASD-A2 answers in 0x1018. The vendor ID is Delta Electronics' (CiA-assigned);
// the product code is ASSUMED (no CANopen EDS of the ASD-A2-M at hand): check 0x1018 sub 2 of your
// drive and set canopen.*_expected_product_code.
inline constexpr std::uint32_t kDeltaVendorId = 0x000001DD;
inline constexpr std::uint32_t kProductCode = 0x000A2000;

// P3-01 code of a bit rate (4 = 1 Mbit/s ... 0 = 125 kbit/s); -1 when the drive has none.
int baud_code(long bitrate_kbit_s);

struct Alarm {
  const char* id;      // as the drive's panel shows it: "AL006"
  std::uint16_t code;  // 0x603F / EMCY error code
  const char* name;
  bool jam_signature;  // the overload pair: what a jammed screw trips
};
// Codes seen for the ASD-A2-E (docs/architecture.md section 6).
std::span<const Alarm> alarm_table();
const Alarm* find_alarm(std::uint16_t code);            // nullptr when the code is not in the table
inline constexpr std::uint16_t kOverloadCode = 0x3230;  // AL006
// An EMCY code this drive sends: 0x0000 (error reset), a code of alarm_table(), or a CiA 301
// communication or protocol error (0x81xx, 0x82xx), which any CANopen slave may raise. Any other
// code on the drive's EMCY COB-ID is junk (docs/architecture.md section 6.2).
bool sends_emcy_code(std::uint16_t code);

// Limits a measured sample must keep (docs/architecture.md section 6.2), in output units; from the
// config's plausibility section (drivers/from_config.cpp). Unlimited unless configured.
struct Plausibility {
  double speed_max_output_rpm = std::numeric_limits<double>::infinity();
  // Speed may not rise (or change sign) faster than this; it may fall to zero at once (a stall).
  double acceleration_max_output_rpm_s = std::numeric_limits<double>::infinity();
  double torque_max_percent = std::numeric_limits<double>::infinity();
  double torque_slew_max_percent_s = std::numeric_limits<double>::infinity();
  double sample_period_s = 0.0;  // the SYNC period: two samples are at least this far apart
  double emcy_max_per_s = std::numeric_limits<double>::infinity();  // more EMCYs in one second: junk
};

struct Profile {
  double gear_ratio = 1.0;                   // motor revolutions per output revolution
  double lead_mm_per_rev = 0.0;              // travel per output revolution (traverse); 0 for a rotary axis
  double velocity_unit_rpm = 0.1;            // 0x606C / 0x60FF unit (seen for the A2-E; unconfirmed for -M)
  double torque_unit_percent = 0.1;          // 0x6077 unit, % of rated torque
  std::uint32_t profile_acceleration = 200;  // 0x6083, drive units (unconfirmed)
  std::uint32_t profile_deceleration = 200;  // 0x6084, drive units (unconfirmed)
  // When the master's heartbeat stops: quick stop (0x6007 = 3, written and read back at boot)
  // after master_consumer_timeout (0x1016; 0: the master's default). Off: 0x6007 is not written.
  bool quick_stop_on_lost_master = false;
  std::chrono::milliseconds master_consumer_timeout{0};
  // The identity the node must answer at boot (0x1018); none: not checked.
  std::optional<canopen::ExpectedIdentity> expected_identity;
  Plausibility plausibility;
};

// Conversions between output quantities and drive units, through gear ratio (and lead).
std::int32_t output_rpm_to_units(const Profile& p, double output_rpm);
double units_to_output_rpm(const Profile& p, std::int32_t units);
double output_rpm_to_mm_s(const Profile& p, double output_rpm);  // lead / 60 per rpm
double mm_s_to_output_rpm(const Profile& p, double speed_mm_s);
double units_to_torque_percent(const Profile& p, std::int16_t units);

// RPDO1: controlword (16) + target velocity (32); TPDO1: statusword (16) + actual velocity (32);
// TPDO2: actual torque (16) + error code (16) + mode display (8); all synchronous, every SYNC.
// RPDO2-4 and TPDO3-4 are configured disabled so nothing stale goes out. Then 0x6083, 0x6084 and,
// with quick_stop_on_lost_master, 0x6007 = quick stop (verified).
ds402::Cia402Layout pdo_layout(const Profile& profile);

class AsdaA2Drive : public ds402::Cia402Drive {
 public:
  AsdaA2Drive(canopen::NodeId node, const Profile& profile);

  const Profile& profile() const { return profile_; }
  std::chrono::milliseconds master_consumer_timeout() const override { return profile_.master_consumer_timeout; }
  std::optional<canopen::ExpectedIdentity> expected_identity() const override { return profile_.expected_identity; }
  // Rotary output (screw): rpm at the gearbox output.
  void set_target_output_rpm(double output_rpm) { set_target_velocity(output_rpm_to_units(profile_, output_rpm)); }
  double actual_output_rpm() const { return units_to_output_rpm(profile_, feedback().velocity_actual); }
  // Linear output (traverse, needs a lead): mm/s.
  void set_target_speed_mm_s(double speed_mm_s) { set_target_output_rpm(mm_s_to_output_rpm(profile_, speed_mm_s)); }
  double actual_speed_mm_s() const { return output_rpm_to_mm_s(profile_, actual_output_rpm()); }
  double actual_torque_percent() const { return units_to_torque_percent(profile_, feedback().torque_actual); }
  // The alarm 0x603F names now; nullptr when none or unknown (then see feedback().error_code).
  const Alarm* alarm() const { return feedback().error_code == 0 ? nullptr : find_alarm(feedback().error_code); }

 protected:
  // Profile::plausibility against the last accepted sample: speed and torque within their limits,
  // speed rising no faster than the acceleration limit, torque changing no faster than its slew
  // limit, each over the time since that sample (at least one sample period) plus one drive unit.
  bool plausible(const ds402::Feedback& last, const ds402::Feedback& candidate) const noexcept override;

 private:
  Profile profile_;
};

}  // namespace afsd::asda_a2
