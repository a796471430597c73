// afsd-replay's candump log reader (tools/replay/candump_log.hpp) on arbitrary text: each line by
// parse_candump_line(), the whole input by read_candump_log(). A line is either refused with a
// reason or gives a frame the bus could carry (an ID in its range, at most 8 data bytes, a known
// direction); the whole log is either read or refused with a LogFormatError naming FILE:LINE.
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <string_view>

#include "tools/replay/candump_log.hpp"

namespace {

void check(const afsd::replay::LoggedFrame& f) {
  const bool id_in_range = f.frame.extended ? f.frame.id <= 0x1FFFFFFF : f.frame.id <= 0x7FF;
  const bool direction_known = f.direction == 'R' || f.direction == 'T' || f.direction == '?';
  if (!id_in_range || f.frame.len > 8 || !direction_known || f.interface.empty() || f.time_unix_ns < 0) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string_view rest = text;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    const std::string_view line = rest.substr(0, end);
    rest.remove_prefix(end == std::string_view::npos ? rest.size() : end + 1);
    std::string error;
    if (const auto frame = afsd::replay::parse_candump_line(line, error)) {
      check(*frame);
    } else if (error.empty()) {
      std::abort();  // a refusal says why
    }
  }
  std::istringstream in(text);
  try {
    for (const auto& frame : afsd::replay::read_candump_log(in, "fuzz.log")) check(frame);
  } catch (const afsd::replay::LogFormatError& e) {
    if (std::string_view(e.what()).rfind("fuzz.log:", 0) != 0) std::abort();
  }
  return 0;
}
