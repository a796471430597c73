// A private copy of the shipped config/ directory per test, with helpers to edit it by key and to
// load it expecting a refusal. Shared by the config tests of every layer.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "config/feeder_config.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tests/support/yaml_edit.hpp"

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
  // Sets `dotted_key` ("control.loop_rate_hz") of `file` (default: the config) to `value` through
  // the parsed YAML (tests/support/yaml_edit.hpp); a key the file lacks is added.
  template <typename T>
  void set(const std::filesystem::path& file, const std::string& dotted_key, const T& value) {
    set_in_file(file, dotted_key, value);
  }
  template <typename T>
  void set(const std::string& dotted_key, const T& value) {
    set(config(), dotted_key, value);
  }
  // Removes `dotted_key` (a key or a whole section) from the config; fails if it is not there.
  void erase(const std::string& dotted_key) { erase_in_file(config(), dotted_key); }
  // The 1-based line of `dotted_key` in `file` (default: the config), as the loader reports it.
  static int line_of(const std::filesystem::path& file, const std::string& dotted_key) {
    return line_of_key(file, dotted_key);
  }
  int line_of(const std::string& dotted_key) const { return line_of(config(), dotted_key); }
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
