#include "daemon/recorder/time_text.hpp"

#include <time.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace afsd::recorder {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

tm utc_of(std::int64_t unix_ns, std::int64_t& fraction_ns) {
  std::int64_t s = unix_ns / kNsPerS;
  fraction_ns = unix_ns % kNsPerS;
  if (fraction_ns < 0) {
    fraction_ns += kNsPerS;
    --s;
  }
  const time_t t = static_cast<time_t>(s);
  tm out{};
  gmtime_r(&t, &out);
  return out;
}

}  // namespace

std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

std::string iso_utc(std::int64_t unix_ns) {
  std::int64_t fraction_ns = 0;
  const tm t = utc_of(unix_ns, fraction_ns);
  char text[96];
  std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%06ldZ", t.tm_year + 1900, t.tm_mon + 1, t.tm_mday,
                t.tm_hour, t.tm_min, t.tm_sec, static_cast<long>(fraction_ns / 1000));
  return text;
}

std::string file_stamp_utc(std::int64_t unix_ns) {
  std::int64_t fraction_ns = 0;
  const tm t = utc_of(unix_ns, fraction_ns);
  char text[96];
  std::snprintf(text, sizeof text, "%04d%02d%02dT%02d%02d%02d.%03ldZ", t.tm_year + 1900, t.tm_mon + 1, t.tm_mday,
                t.tm_hour, t.tm_min, t.tm_sec, static_cast<long>(fraction_ns / 1'000'000));
  return text;
}

std::optional<std::int64_t> parse_since(const std::string& text, std::int64_t now_unix_ns) {
  if (text.empty()) return std::nullopt;
  if (text[0] == '@') {
    // Whole seconds and up to 9 digits of fraction, as integers: a double holds a Unix time to
    // about 0.2 us only.
    const std::size_t dot = text.find('.');
    const std::string whole = text.substr(1, dot == std::string::npos ? std::string::npos : dot - 1);
    const std::string fraction = dot == std::string::npos ? "" : text.substr(dot + 1);
    const auto digits = [](const std::string& d) {
      return std::all_of(d.begin(), d.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
    };
    if (whole.empty() || whole.size() > 11 || !digits(whole) || fraction.size() > 9 || !digits(fraction) ||
        (dot != std::string::npos && fraction.empty())) {
      return std::nullopt;
    }
    const std::int64_t seconds = std::strtoll(whole.c_str(), nullptr, 10);
    if (seconds >= 100000000000LL) return std::nullopt;
    return seconds * kNsPerS +
           (fraction.empty() ? 0
                             : std::strtoll((fraction + std::string(9 - fraction.size(), '0')).c_str(), nullptr, 10));
  }
  // An age: digits (a fraction allowed) and one unit.
  {
    char* end = nullptr;
    const double amount = std::strtod(text.c_str(), &end);
    if (end != text.c_str() && end[0] != '\0' && end[1] == '\0' && std::isdigit(static_cast<unsigned char>(text[0])) &&
        amount >= 0.0 && amount < 1e7) {
      const double unit_s = end[0] == 's'   ? 1.0
                            : end[0] == 'm' ? 60.0
                            : end[0] == 'h' ? 3600.0
                            : end[0] == 'd' ? 86400.0
                                            : 0.0;
      if (unit_s > 0.0) return now_unix_ns - static_cast<std::int64_t>(amount * unit_s * 1e9);
    }
  }
  // ISO 8601 UTC.
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0.0;
  int used = 0;
  const int fields = std::sscanf(text.c_str(), "%4d-%2d-%2d%n", &year, &month, &day, &used);
  if (fields != 3 || used != 10) return std::nullopt;
  std::size_t at = 10;
  if (at < text.size()) {
    if (text[at] != 'T' && text[at] != ' ') return std::nullopt;
    ++at;
    int time_used = 0;
    if (std::sscanf(text.c_str() + at, "%2d:%2d:%lf%n", &hour, &minute, &second, &time_used) != 3) {
      if (std::sscanf(text.c_str() + at, "%2d:%2d%n", &hour, &minute, &time_used) != 2) return std::nullopt;
    }
    at += static_cast<std::size_t>(time_used);
    if (at < text.size() && text[at] == 'Z') ++at;
    if (at != text.size()) return std::nullopt;
  }
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || !(second >= 0.0 && second < 61.0)) {
    return std::nullopt;
  }
  tm t{};
  t.tm_year = year - 1900;
  t.tm_mon = month - 1;
  t.tm_mday = day;
  t.tm_hour = hour;
  t.tm_min = minute;
  const time_t whole = timegm(&t);
  return static_cast<std::int64_t>(whole) * kNsPerS + std::llround(second * 1e9);
}

}  // namespace afsd::recorder
