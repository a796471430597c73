// The alarm codes the daemon raises itself, in one place (docs/alarms.md lists them for the
// operator: keep the two in sync). Drive alarms keep their own 0x603F / EMCY codes.
#pragma once

#include <cstdint>

namespace afsd::daemon::alarm_code {

// The jam supervisor (daemon/control/jam_supervisor.hpp).
inline constexpr std::uint32_t kJamDetected = 0xA001;   // error: jam detected, clearing
inline constexpr std::uint32_t kJamCleared = 0xA002;    // warning: cleared by reverse and forward turns
inline constexpr std::uint32_t kJamLockedOut = 0xA003;  // critical: not cleared (max_tries, a fault while clearing)

// The bus and the drives.
inline constexpr std::uint32_t kHeartbeatLost = 0xA010;        // critical: a drive's heartbeat stopped
inline constexpr std::uint32_t kHeartbeatRegained = 0xA011;    // info: it is back
inline constexpr std::uint32_t kBusState = 0xA012;             // warning, critical when the bus is unusable
inline constexpr std::uint32_t kDriveFault = 0xA013;           // critical: safe stop, the reason in the text
inline constexpr std::uint32_t kDriveEmcy = 0xA014;            // reserved: an EMCY goes out under its own code
inline constexpr std::uint32_t kBootFailed = 0xA015;           // critical: a drive did not boot
inline constexpr std::uint32_t kDriveNotOperational = 0xA016;  // critical: a drive left NMT operational
inline constexpr std::uint32_t kIdentityMismatch = 0xA017;     // critical: a node's 0x1018 is not its role's
inline constexpr std::uint32_t kBusJunk = 0xA018;              // warning: frames dropped as junk, once per burst
inline constexpr std::uint32_t kBusIntegrity = 0xA019;         // critical: implausible samples in a row, safe stop
inline constexpr std::uint32_t kBusOffRestart =
    0xA01A;  // warning: the daemon restarted the interface; critical: it could not

// Operator and configuration.
inline constexpr std::uint32_t kCommandRejected = 0xA020;  // warning: a command failed validation
inline constexpr std::uint32_t kConfigReloaded = 0xA030;   // reserved: reloads go to the log
inline constexpr std::uint32_t kConfigRejected = 0xA031;   // reserved: rejected reloads go to the log

// Timing.
inline constexpr std::uint32_t kOverrun = 0xA040;  // reserved: overruns are in the log and afsd/loop_health

// The DEM twin (daemon/dem): raised by the DEM thread, published through the loop.
inline constexpr std::uint32_t kDemFailed = 0xA050;         // error: the DEM thread stopped; the model runs alone
inline constexpr std::uint32_t kDemJamDisagrees = 0xA051;   // warning: DEM jam verdict contradicts the model's
inline constexpr std::uint32_t kDemCalibrated = 0xA052;     // info: new model coefficients in use
inline constexpr std::uint32_t kDemWorkerLost = 0xA053;     // warning: a remote worker vanished or timed out
inline constexpr std::uint32_t kDemPowderRefused = 0xA054;  // warning: no DEM for this powder (bed too large)

// The event log (daemon/recorder): how the previous run ended, raised once at start.
inline constexpr std::uint32_t kPreviousRunUnclean = 0xA060;  // warning: it was killed, crashed or lost power
inline constexpr std::uint32_t kPreviousRunClean = 0xA061;    // info: it stopped in sequence

}  // namespace afsd::daemon::alarm_code
