// A private copy of the shipped config/ directory per test, with helpers to edit it and to load
// it expecting a refusal. Shared by the config tests of every layer.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "config/feeder_config.hpp"
#include "models/yaml/yaml_reader.hpp"

namespace afsd::test {

class ConfigFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("afsd-config-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    // The whole shipped directory, so every file the config names comes along.
    std::filesystem::copy(std::filesystem::path(AFSD_SOURCE_DIR) / "config", dir_,
                          std::filesystem::copy_options::recursive);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path config() const { return dir_ / "afsd-feeder.yaml"; }
  std::filesystem::path powder(const std::string& name) const { return dir_ / "powders" / (name + ".yaml"); }

  static std::string text(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // Replaces the first occurrence of `from` in `file` (default: the config); fails if it is not there.
  void edit(const std::filesystem::path& file, const std::string& from, const std::string& to) {
    std::string t = text(file);
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    std::ofstream(file) << t;
  }
  void replace(const std::string& from, const std::string& to) { edit(config(), from, to); }
  // Removes every line of the config containing `needle`.
  void drop_lines(const std::string& needle) {
    std::istringstream in(text(config()));
    std::string out, line;
    while (std::getline(in, line)) {
      if (line.find(needle) == std::string::npos) out += line + "\n";
    }
    std::ofstream(config()) << out;
  }
  // 1-based line of the first line of `file` containing `needle`; -1 when none does.
  static int line_of(const std::filesystem::path& file, const std::string& needle) {
    std::istringstream in(text(file));
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find(needle) != std::string::npos) return n;
    }
    return -1;
  }
  int line_of(const std::string& needle) const { return line_of(config(), needle); }
  // Loads the config expecting a ConfigError; returns it.
  config::ConfigError expect_error() {
    try {
      config::load_feeder_config(config());
    } catch (const config::ConfigError& e) {
      return e;
    }
    ADD_FAILURE() << "config loaded but should have been refused";
    return config::ConfigError("", 0, "", "");
  }

  std::filesystem::path dir_;
};

}  // namespace afsd::test
