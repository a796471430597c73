// Reader of candump's log format (`candump -L`, the flight recorder's frames.log):
//   (1436509052.249713) can0 123#DEADBEEF [R|T]
// an 11-bit ID as 3 hex digits, a 29-bit one as 8, data as up to 8 hex byte pairs (a '.' between
// bytes allowed), `ID#R` (or `ID#R<len>`) for a remote frame; the optional last word says whether the
// recording daemon received (R) or sent (T) it. CAN FD frames (`ID##...`) are refused.
#pragma once

#include <cstdint>
#include <istream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/can/can_bus.hpp"

namespace afsd::replay {

struct LoggedFrame {
  std::int64_t time_unix_ns = 0;
  std::string interface;
  can::Frame frame;
  char direction = '?';  // 'R' received, 'T' sent, '?' not given (plain candump)
};

// A line that is not in the format: what is wrong with it, located as FILE:LINE.
class LogFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One line; nullopt and `error` set to what is wrong with it.
std::optional<LoggedFrame> parse_candump_line(std::string_view line, std::string& error);

// Every frame of a log, in file order; blank lines are skipped. Throws LogFormatError naming
// `source`, the line number and the problem for the first bad line.
std::vector<LoggedFrame> read_candump_log(std::istream& in, const std::string& source);

}  // namespace afsd::replay
