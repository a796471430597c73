#include "tools/replay/candump_log.hpp"

#include <cctype>
#include <limits>

namespace afsd::replay {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

std::string_view next_word(std::string_view& rest) {
  while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.remove_prefix(1);
  std::size_t n = 0;
  while (n < rest.size() && rest[n] != ' ' && rest[n] != '\t') ++n;
  const std::string_view word = rest.substr(0, n);
  rest.remove_prefix(n);
  return word;
}

}  // namespace

std::optional<LoggedFrame> parse_candump_line(std::string_view line, std::string& error) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::string_view rest = line;
  LoggedFrame out;

  // (sec.usec)
  const std::string_view stamp = next_word(rest);
  const std::size_t dot = stamp.find('.');
  if (stamp.size() < 4 || stamp.front() != '(' || stamp.back() != ')' || dot == std::string_view::npos) {
    error = "no timestamp: expected (seconds.microseconds) first";
    return std::nullopt;
  }
  const std::string_view seconds = stamp.substr(1, dot - 1);
  const std::string_view micros = stamp.substr(dot + 1, stamp.size() - dot - 2);
  if (!all_digits(seconds) || seconds.size() > 11 || !all_digits(micros) || micros.size() != 6) {
    error = "bad timestamp '" + std::string(stamp) + "': expected (seconds.microseconds), six digits after the point";
    return std::nullopt;
  }
  // Nanoseconds since 1970 in 64 bits end in 2262: eleven digits of seconds would overflow them.
  constexpr long long kMaxSeconds = (std::numeric_limits<std::int64_t>::max() - 999'999'000LL) / 1'000'000'000LL;
  const long long whole_s = std::stoll(std::string(seconds));
  if (whole_s > kMaxSeconds) {
    error = "timestamp '" + std::string(stamp) + "' out of range: at most " + std::to_string(kMaxSeconds) +
            " seconds (nanoseconds since 1970 in 64 bits)";
    return std::nullopt;
  }
  out.time_unix_ns = whole_s * 1'000'000'000LL + std::stoll(std::string(micros)) * 1000LL;

  out.interface = std::string(next_word(rest));
  if (out.interface.empty()) {
    error = "no interface name after the timestamp";
    return std::nullopt;
  }

  const std::string_view text = next_word(rest);
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) {
    error = "no frame: expected ID#DATA after the interface";
    return std::nullopt;
  }
  const std::string_view id = text.substr(0, hash);
  std::string_view data = text.substr(hash + 1);
  if (id.size() != 3 && id.size() != 8) {
    error = "bad CAN ID '" + std::string(id) + "': 3 hex digits (11-bit) or 8 (29-bit)";
    return std::nullopt;
  }
  std::uint32_t value = 0;
  for (char c : id) {
    const int v = hex_value(c);
    if (v < 0) {
      error = "bad CAN ID '" + std::string(id) + "': not hexadecimal";
      return std::nullopt;
    }
    value = value << 4 | static_cast<std::uint32_t>(v);
  }
  out.frame.extended = id.size() == 8;
  if ((!out.frame.extended && value > 0x7FF) || (out.frame.extended && value > 0x1FFFFFFF)) {
    error = "CAN ID '" + std::string(id) + "' out of range (0x7FF for 11 bits, 0x1FFFFFFF for 29)";
    return std::nullopt;
  }
  out.frame.id = value;
  if (!data.empty() && data.front() == '#') {
    error = "CAN FD frame (ID##...): not supported; the drives use classic CAN";
    return std::nullopt;
  }
  if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) {
    out.frame.rtr = true;
    data.remove_prefix(1);
    if (data.size() == 1 && data[0] >= '0' && data[0] <= '8') {
      out.frame.len = static_cast<std::uint8_t>(data[0] - '0');
    } else if (!data.empty()) {
      error = "bad remote frame '" + std::string(text) + "': ID#R or ID#R<length 0..8>";
      return std::nullopt;
    }
  } else {
    std::size_t i = 0;
    while (i < data.size()) {
      if (data[i] == '.') {
        ++i;
        continue;
      }
      const int hi = hex_value(data[i]);
      const int lo = i + 1 < data.size() ? hex_value(data[i + 1]) : -1;
      if (hi < 0 || lo < 0) {
        error = "bad data '" + std::string(data) + "': hex byte pairs expected";
        return std::nullopt;
      }
      if (out.frame.len == 8) {
        error = "more than 8 data bytes in '" + std::string(data) + "'";
        return std::nullopt;
      }
      out.frame.data[out.frame.len++] = static_cast<std::uint8_t>(hi << 4 | lo);
      i += 2;
    }
  }

  const std::string_view direction = next_word(rest);
  if (direction == "R" || direction == "T") {
    out.direction = direction[0];
  } else if (!direction.empty()) {
    error = "unexpected '" + std::string(direction) + "' after the frame: only R (received) or T (sent) may follow";
    return std::nullopt;
  }
  if (!next_word(rest).empty()) {
    error = "unexpected text after the direction";
    return std::nullopt;
  }
  return out;
}

std::vector<LoggedFrame> read_candump_log(std::istream& in, const std::string& source) {
  std::vector<LoggedFrame> frames;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::string error;
    auto frame = parse_candump_line(line, error);
    if (!frame) throw LogFormatError(source + ":" + std::to_string(number) + ": " + error);
    frames.push_back(std::move(*frame));
  }
  return frames;
}

}  // namespace afsd::replay
