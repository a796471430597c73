// The loop's lifecycle on the wire (afsd/setpoint's `lifecycle`, idl/common.idl): every state the loop
// has goes out as the state of the same name, and the IDL's order is the wire enum's.
#include <gtest/gtest.h>

#include <string>

#include "daemon/feeder_loop.hpp"
#include "idl/common.h"

namespace afsd::daemon {
namespace {

TEST(Lifecycle, EveryStateGoesOnTheWireUnderItsOwnName) {
  for (const Lifecycle state : {Lifecycle::kBooting, Lifecycle::kEnabling, Lifecycle::kRunning, Lifecycle::kSafeStop,
                                Lifecycle::kStopping, Lifecycle::kStopped, Lifecycle::kFailed}) {
    EXPECT_EQ(std::string(dds::to_string(wire_lifecycle(state))), to_string(state));
  }
}

TEST(Lifecycle, TheWireEnumIsTheIdlsInOrder) {
  EXPECT_EQ(static_cast<int>(dds::Lifecycle::kBooting), static_cast<int>(msg::LIFECYCLE_BOOTING));
  EXPECT_EQ(static_cast<int>(dds::Lifecycle::kRunning), static_cast<int>(msg::LIFECYCLE_RUNNING));
  EXPECT_EQ(static_cast<int>(dds::Lifecycle::kSafeStop), static_cast<int>(msg::LIFECYCLE_SAFE_STOP));
  EXPECT_EQ(static_cast<int>(dds::Lifecycle::kFailed), static_cast<int>(msg::LIFECYCLE_FAILED));
  EXPECT_STREQ(dds::to_string(static_cast<dds::Lifecycle>(7)), "unknown");
}

}  // namespace
}  // namespace afsd::daemon
