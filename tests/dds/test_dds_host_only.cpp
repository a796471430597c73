// The shipped default DDS profile keeps the daemon on this host: a participant in another network
// namespace, which has an address of its own on a veth link to this host (for IP, another host on
// the rig's network), cannot reach afsd-feederd's command reader, while a participant on this host's
// loopback can. The same namespace does reach a daemon whose profile accepts UDP on every interface
// (what the profile shipped before did), so the refusal is the profile's doing, not the test's.
// Making the namespace needs root (CAP_NET_ADMIN); without it the test skips and says why.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/daemon_fixture.hpp"
#include "tests/support/netns.hpp"

namespace {

using namespace afsd::test;
namespace fs = std::filesystem;

// A participant profile with UDPv4 alone (no shared memory, which would cross namespaces on one
// machine where no network does): on `interface` only, or every interface when empty, discovering
// through unicast to `peer` (Fast DDS's well-known ports for the first participants on it).
std::string udp_profile(const std::string& interface, const std::string& peer) {
  std::string whitelist;
  if (!interface.empty()) {
    whitelist = "<interfaceWhiteList><address>" + interface + "</address></interfaceWhiteList>";
  }
  return R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor><transport_id>udp</transport_id><type>UDPv4</type>)" +
         whitelist + R"(</transport_descriptor>
    </transport_descriptors>
    <participant profile_name="afsd_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>udp</transport_id></userTransports>
        <builtin><initialPeersList><locator><udpv4><address>)" +
         peer + R"(</address></udpv4></locator></initialPeersList></builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
)";
}

class HostOnlyDds : public Daemon {
 protected:
  void SetUp() override {
    Daemon::SetUp();
    if (const std::string why = netns_.create(); !why.empty()) GTEST_SKIP() << why;
    std::ofstream(dir_ / "remote.xml") << udp_profile("", netns_.host_address());
    std::ofstream(dir_ / "loopback.xml") << udp_profile("127.0.0.1", "127.0.0.1");
  }

  // afsd-cmd from the other namespace, as another host on the rig's network would send it.
  ProcessResult remote_cmd(int timeout_s) {
    return run_process(netns_.inside({kBin + "/afsd-cmd", "--domain-id", std::to_string(domain_), "--profile-file",
                                      (dir_ / "remote.xml").string(), "--timeout-s", std::to_string(timeout_s),
                                      "--sender", "other-host", "disable"}));
  }

  VethNamespace netns_;
};

TEST_F(HostOnlyDds, AnotherHostReachesTheCommandReaderOnlyWhenTheProfileOpensIt) {
  // UDP on every interface, no shared memory: the namespace is a host on the network and its
  // command gets through.
  std::ofstream(dir_ / "fastdds-profile.xml", std::ios::trunc) << udp_profile("", "127.0.0.1");
  start();
  const ProcessResult open = remote_cmd(60);
  ASSERT_EQ(open.exit_code, 0) << "the test's namespace does not reach an open daemon, so it proves nothing: "
                               << open.err << open.out;
  daemon_->signal(SIGTERM);
  ASSERT_EQ(daemon_->wait(), 0);

  // The shipped default: shared memory and loopback UDP only.
  fs::copy_file(fs::path(AFSD_SOURCE_DIR) / "config" / "fastdds-profile.xml", dir_ / "fastdds-profile.xml",
                fs::copy_options::overwrite_existing);
  start_daemon();
  // A participant on this host's loopback, UDP alone (not shared memory), is answered...
  const ProcessResult local =
      run_process({kBin + "/afsd-cmd", "--domain-id", std::to_string(domain_), "--profile-file",
                   (dir_ / "loopback.xml").string(), "--timeout-s", "60", "--sender", "this-host", "disable"});
  EXPECT_EQ(local.exit_code, 0) << local.err << local.out;
  // ...the other host finds no daemon: exit 2, no reply in time.
  const ProcessResult closed = remote_cmd(15);
  EXPECT_EQ(closed.exit_code, 2) << closed.err << closed.out;
  // The daemon logs each command it receives with its sender: the other host's never arrived.
  daemon_->signal(SIGTERM);
  ASSERT_EQ(daemon_->wait(), 0);
  const std::string log = read_text(dir_ / "daemon.err");
  EXPECT_NE(log.find("this-host"), std::string::npos) << log;
  EXPECT_EQ(log.find("from 'other-host'"), std::string::npos) << log;  // its command (the event log's
  // report of the previous run, printed at start, names the earlier daemon's)
}

}  // namespace
