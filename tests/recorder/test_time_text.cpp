// The event log's times and afsd-monitor's --since argument (docs/recorder.md).
#include <gtest/gtest.h>

#include "daemon/recorder/time_text.hpp"

namespace {

using afsd::recorder::iso_utc;
using afsd::recorder::parse_since;

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t k2026_12_16 = 1797379200;  // 2026-12-16T00:00:00Z
constexpr std::int64_t kHourS = 3600;
constexpr std::int64_t kMinuteS = 60;

TEST(TimeText, IsoUtcWithMicroseconds) {
  EXPECT_EQ(iso_utc(k2026_12_16 * kS + 18 * kHourS * kS + 40 * kMinuteS * kS + 123456789),
            "2026-12-16T18:40:00.123456Z");
  EXPECT_EQ(afsd::recorder::file_stamp_utc(k2026_12_16 * kS + 5 * kS + 7'000'000), "20261216T000005.007Z");
}

TEST(TimeText, SinceTakesIsoTimesAgesAndUnixSeconds) {
  const std::int64_t now = (k2026_12_16 + 86400) * kS;
  EXPECT_EQ(parse_since("2026-12-16T18:40:00Z", now), (k2026_12_16 + 18 * kHourS + 40 * kMinuteS) * kS);
  EXPECT_EQ(parse_since("2026-12-16 18:40:00.5", now), (k2026_12_16 + 18 * kHourS + 40 * kMinuteS) * kS + kS / 2);
  EXPECT_EQ(parse_since("2026-12-16T18:40", now), (k2026_12_16 + 18 * kHourS + 40 * kMinuteS) * kS);
  EXPECT_EQ(parse_since("2026-12-16", now), k2026_12_16 * kS);
  EXPECT_EQ(parse_since("90s", now), now - 90 * kS);
  EXPECT_EQ(parse_since("15m", now), now - 900 * kS);
  EXPECT_EQ(parse_since("2h", now), now - 7200 * kS);
  EXPECT_EQ(parse_since("1d", now), now - 86400 * kS);
  EXPECT_EQ(parse_since("@1797379200", now), k2026_12_16 * kS);
  // Round trip of what the log writes.
  EXPECT_EQ(parse_since(iso_utc(now + 123456000), now), now + 123456000);
}

TEST(TimeText, SinceRefusesAnythingElse) {
  for (const char* bad : {"", "yesterday", "15", "15x", "-5m", "2026-13-01", "2026-12-16T25:00:00Z",
                          "2026-12-16T18:40:00Zjunk", "@", "@abc", "@1.", "@1.2.3", "@-5", "2026/12/16"}) {
    EXPECT_FALSE(parse_since(bad, 0).has_value()) << bad;
  }
}

// The microseconds the event log writes come back exactly: 32.449456 is 32.44945599999... in binary,
// which truncated would lose a microsecond.
TEST(TimeText, MicrosecondsThatBinaryCannotHoldComeBackExactly) {
  EXPECT_EQ(parse_since("2026-12-20T21:12:32.449456Z", 0).value(), 1797801152449456000LL);
  EXPECT_EQ(parse_since("@1797801152.449456", 0).value() / 1000, 1797801152449456LL);
}

}  // namespace
