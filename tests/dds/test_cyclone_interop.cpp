// Another DDS implementation against the daemon: afsd-cyclone-client, on Eclipse Cyclone DDS with
// the types Cyclone's idlc generates from idl/, reads afsd/setpoint and afsd/drive_state and sends
// an enable that the daemon (Fast DDS, its shipped profile) accepts and afsd-monitor then shows.
// So the wire types, topic names and QoS are plain DDS (docs/dds-interop.md).
#include <gtest/gtest.h>

#include <string>

#include "tests/support/daemon_fixture.hpp"

namespace {

using namespace afsd::test;

const std::string kClient = kBin + "/afsd-cyclone-client";
const std::string kCycloneConfig =
    std::string("CYCLONEDDS_URI=file://") + AFSD_SOURCE_DIR + "/tools/cyclone-client/cyclonedds-loopback.xml";

std::size_t count_lines(const std::string& text, const std::string& start) {
  std::size_t n = 0;
  for (std::size_t at = text.find(start); at != std::string::npos; at = text.find("\n" + start, at + 1)) ++n;
  return n;
}

TEST_F(Daemon, CycloneDdsClientReadsTheTelemetryAndItsEnableIsAccepted) {
  start();
  start_monitor();
  const auto r = run_process({"/usr/bin/env", kCycloneConfig, kClient, "--domain-id", std::to_string(domain_),
                              "--samples", "3", "--command", "enable", "--timeout-s", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_GE(count_lines(r.out, "setpoint cycle="), 3u) << r.out;
  // Both drives, keyed by node: the shipped config's screw is node 1, the traverse node 2.
  EXPECT_NE(r.out.find("drive_state node_id=1 role=0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("drive_state node_id=2 role=1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gap_mm=3.000"), std::string::npos) << r.out;  // rig.gap_mm of the shipped config
  EXPECT_NE(r.out.find("reply id=1 accepted=1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("state enabled=1"), std::string::npos) << r.out;
  // The daemon's own view, over Fast DDS.
  EXPECT_TRUE(wait_for_sample(
      "setpoint", [](const json& s) { return s["enabled"].get<bool>(); }, 10.0));
}

}  // namespace
