// A network namespace joined to this one by a veth pair, for tests that need "another host" on one
// machine: a participant inside has an address of its own and no way to this host's loopback.
// Making it needs root (CAP_NET_ADMIN); create() says why when it cannot, for GTEST_SKIP.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/process.hpp"

namespace afsd::test {

inline std::string ip_program() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (std::filesystem::exists(p)) return p;
  }
  return "";
}

// A network namespace joined to this one by a veth pair: 10.251.N.1 here, 10.251.N.2 there, with a
// default route back through this host. Names and addresses from the test's process ID, so two test
// processes do not collide.
class VethNamespace {
 public:
  // Empty when it is up; otherwise why not (the test skips with it).
  std::string create() {
    ip_ = ip_program();
    if (ip_.empty()) return "no ip(8) (iproute2) on this machine";
    const std::string id = std::to_string(::getpid());
    name_ = "afsd-test-" + id;
    host_if_ = "afsdh" + id;
    ns_if_ = "afsdn" + id;
    const std::string net = "10.251." + std::to_string(::getpid() % 256) + ".";
    host_address_ = net + "1";
    ns_address_ = net + "2";
    if (const auto r = run_process({ip_, "netns", "add", name_}); r.exit_code != 0) {
      return "cannot make a network namespace (needs root or CAP_NET_ADMIN): ip netns add: " + r.err;
    }
    created_ = true;
    const std::vector<std::vector<std::string>> steps = {
        {ip_, "link", "add", host_if_, "type", "veth", "peer", "name", ns_if_},
        {ip_, "link", "set", ns_if_, "netns", name_},
        {ip_, "addr", "add", host_address_ + "/24", "dev", host_if_},
        {ip_, "link", "set", host_if_, "up"},
        {ip_, "netns", "exec", name_, ip_, "addr", "add", ns_address_ + "/24", "dev", ns_if_},
        {ip_, "netns", "exec", name_, ip_, "link", "set", ns_if_, "up"},
        {ip_, "netns", "exec", name_, ip_, "link", "set", "lo", "up"},
        {ip_, "netns", "exec", name_, ip_, "route", "add", "default", "via", host_address_},
    };
    for (const auto& step : steps) {
      if (const auto r = run_process(step); r.exit_code != 0) {
        std::string command;
        for (const auto& a : step) command += a + " ";
        return "cannot set up the veth link: " + command + ": " + r.err;
      }
    }
    return "";
  }
  ~VethNamespace() {
    if (!created_) return;
    run_process({ip_, "link", "del", host_if_});  // takes its peer in the namespace with it
    run_process({ip_, "netns", "del", name_});
  }

  // argv run inside the namespace.
  std::vector<std::string> inside(const std::vector<std::string>& argv) const {
    std::vector<std::string> out{ip_, "netns", "exec", name_};
    out.insert(out.end(), argv.begin(), argv.end());
    return out;
  }
  const std::string& host_address() const { return host_address_; }

 private:
  std::string ip_, name_, host_if_, ns_if_, host_address_, ns_address_;
  bool created_ = false;
};

}  // namespace afsd::test
