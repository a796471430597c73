// The shipped systemd-networkd file of the rig's CAN interface (config/80-afsd-can0.network,
// docs/install.md) against the shipped config: its BitRate is can.bitrate_kbit_s (they cannot
// drift apart), the interface is the one the unit waits for, the kernel's bus-off restart is on
// exactly when the daemon's (can.bus_off_restart_ms) is off, and every section and key is one
// systemd-networkd 252 (Debian 12) knows. systemd 252 has no verifier for .network files
// (systemd-analyze verify takes units only), so the keys are checked against its documented ones.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "config/feeder_config.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kConfigDir = fs::path(AFSD_SOURCE_DIR) / "config";

using Ini = std::map<std::string, std::map<std::string, std::string>>;

// systemd.network(5) syntax: [Section], Key=Value, # and ; comments.
Ini read_ini(const fs::path& file) {
  Ini ini;
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::string section;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line.front() == '[') {
      EXPECT_EQ(line.back(), ']') << file << ":" << n;
      section = line.substr(1, line.size() - 2);
      continue;
    }
    const auto eq = line.find('=');
    EXPECT_NE(eq, std::string::npos) << file << ":" << n << ": not Key=Value";
    EXPECT_FALSE(section.empty()) << file << ":" << n << ": a key before any section";
    EXPECT_EQ(ini[section].count(line.substr(0, eq)), 0u) << file << ":" << n << ": key given twice";
    ini[section][line.substr(0, eq)] = line.substr(eq + 1);
  }
  return ini;
}

// systemd.network(5) bit rates: a number with an optional K, M or G (1000).
std::uint64_t bit_rate(const std::string& text) {
  std::size_t used = 0;
  const std::uint64_t n = std::stoull(text, &used);
  const std::string suffix = text.substr(used);
  if (suffix.empty()) return n;
  if (suffix == "K") return n * 1000;
  if (suffix == "M") return n * 1000 * 1000;
  if (suffix == "G") return n * 1000 * 1000 * 1000;
  ADD_FAILURE() << "BitRate=" << text << ": unknown suffix";
  return 0;
}

// systemd.time(7) spans as RestartSec takes them: ms, s, min, or bare seconds.
double seconds(const std::string& text) {
  std::size_t used = 0;
  const double n = std::stod(text, &used);
  const std::string unit = text.substr(used);
  if (unit.empty() || unit == "s") return n;
  if (unit == "ms") return n / 1000.0;
  if (unit == "min") return n * 60.0;
  ADD_FAILURE() << "RestartSec=" << text << ": unknown unit";
  return 0.0;
}

TEST(NetworkFile, BitRateIsTheConfigsAndEveryKeyIsKnown) {
  const Ini ini = read_ini(kConfigDir / "80-afsd-can0.network");
  const std::map<std::string, std::set<std::string>> known{
      {"Match", {"Name", "Type", "Driver", "Path", "MACAddress", "Kind"}},
      {"Link", {"RequiredForOnline", "ActivationPolicy", "Unmanaged"}},
      {"CAN",
       {"BitRate", "SamplePoint", "RestartSec", "TripleSampling", "BusErrorReporting", "ListenOnly", "Termination",
        "FDMode", "DataBitRate", "DataSamplePoint"}},
  };
  for (const auto& [section, keys] : ini) {
    ASSERT_TRUE(known.count(section)) << "[" << section << "] is no section this file needs";
    for (const auto& [key, value] : keys) {
      EXPECT_TRUE(known.at(section).count(key)) << "[" << section << "] " << key << "= is not a systemd-networkd key";
    }
  }
  const afsd::config::FeederConfig shipped = afsd::config::load_feeder_config(kConfigDir / "afsd-feeder.yaml");
  ASSERT_TRUE(ini.count("CAN") && ini.at("CAN").count("BitRate"));
  EXPECT_EQ(bit_rate(ini.at("CAN").at("BitRate")), static_cast<std::uint64_t>(shipped.can.bitrate_kbit_s) * 1000)
      << "BitRate= of 80-afsd-can0.network and can.bitrate_kbit_s of afsd-feeder.yaml differ";
  EXPECT_EQ(ini.at("Match").at("Name"), "can0");
  // One restart on bus-off: the kernel's (restart-ms) while the daemon's is off, as shipped.
  ASSERT_TRUE(ini.at("CAN").count("RestartSec"));
  EXPECT_GT(seconds(ini.at("CAN").at("RestartSec")), 0.0);
  EXPECT_EQ(shipped.can.bus_off_restart_ms, 0);
}

TEST(NetworkFile, TheUnitWaitsForTheInterfaceItConfigures) {
  std::ifstream unit(kConfigDir / "afsd-feederd.service.in");
  const std::string text((std::istreambuf_iterator<char>(unit)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("sys-subsystem-net-devices-can0.device"), std::string::npos);
}

}  // namespace
