// The DEM deadline test's skip rule (tests/support/deadline_skip.hpp): overruns while the DEM ran
// count unless the idle window missed deadlines too or the host stole CPU enough for all of them.
#include <gtest/gtest.h>

#include "tests/support/deadline_skip.hpp"

namespace afsd::test {
namespace {

constexpr double kPeriodS = 2e-3;

TEST(DeadlineSkip, NoOverrunsWhileBusyCountsWhateverTheIdleWindowDid) {
  EXPECT_EQ(deadline_skip_reason({5000, 0}, {5000, 7}, 1.0, kPeriodS), "");
}

TEST(DeadlineSkip, OverrunsWhileBusyCountWhenIdleWasCleanAndLittleWasStolen) {
  // 0.004 s stolen covers 2 misses, not 3.
  EXPECT_EQ(deadline_skip_reason({5000, 3}, {5000, 0}, 0.004, kPeriodS), "");
  EXPECT_EQ(deadline_skip_reason({5000, 1}, {5000, 0}, 0.0, kPeriodS), "");
}

TEST(DeadlineSkip, OverrunsWhenIdleTooSaySkip) {
  const std::string why = deadline_skip_reason({5000, 3}, {4000, 1}, 0.0, kPeriodS);
  EXPECT_EQ(why,
            "the machine misses loop deadlines without the DEM too (1 in 4000 idle cycles): the DEM window's 3 "
            "overruns say nothing");
}

TEST(DeadlineSkip, StealEnoughForEveryOverrunSaysSkip) {
  EXPECT_NE(deadline_skip_reason({5000, 2}, {5000, 0}, 0.005, kPeriodS).find("the host took 0.005 s of CPU"),
            std::string::npos);
  EXPECT_NE(deadline_skip_reason({5000, 2}, {5000, 0}, 1.0, kPeriodS), "");
}

}  // namespace
}  // namespace afsd::test
