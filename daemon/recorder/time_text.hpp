// Wall-clock time for the recorder and the event log: CLOCK_REALTIME in nanoseconds, its ISO 8601
// UTC text, and the --since argument of afsd-monitor --events (docs/recorder.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace afsd::recorder {

// CLOCK_REALTIME now (a vDSO read: no system call, safe in the loop).
std::int64_t realtime_ns() noexcept;

// "2026-12-16T18:40:00.123456Z" (microseconds).
std::string iso_utc(std::int64_t unix_ns);
// "20261216T184000.123Z": sortable and fit for a file name.
std::string file_stamp_utc(std::int64_t unix_ns);

// The start of a --since T: an ISO 8601 UTC time ("2026-12-16T18:40:00Z", fractional seconds and a
// space for the T allowed, the Z optional; a date alone means its midnight), or an age before
// `now_unix_ns` ("90s", "15m", "2h", "1d"), or unix seconds after an '@' ("@1765910400"). nullopt
// for anything else.
std::optional<std::int64_t> parse_since(const std::string& text, std::int64_t now_unix_ns);

}  // namespace afsd::recorder
