// Strict YAML reading for configuration files: every value is looked up by key, type-checked and
// range-checked, and keys nobody asked for are rejected. A key given twice in one mapping is refused
// at load (naming both lines), and a quoted value ("0.2") where a number or boolean belongs is text,
// refused with the allowed range. Every error names the file, the line, the
// full key and what is allowed, so an engineer can fix the file without reading code.
// Its own library (afsd_yaml) below config/ and models/dem/io, which both read YAML files through it;
// the names stay in afsd::config, the namespace of everything an engineer writes to configure a run.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>

namespace afsd::config {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, const std::string& problem);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based; 0 when unknown
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

// A number written out in full (the whole text, finite), as CSV fields need it; false otherwise.
bool parse_number_text(const std::string& text, double& value);

// An inclusive or exclusive interval for numbers, with its unit for messages.
struct Range {
  double min;
  double max;
  const char* unit = "";
  bool min_exclusive = false;
  bool contains(double value) const { return (min_exclusive ? value > min : value >= min) && value <= max; }
  std::string describe() const;
};

class YamlMap {
 public:
  // Parses a file; a syntax error or a top level that is not a mapping is a ConfigError.
  static YamlMap load_file(const std::string& path);
  // Parses text (for embedded defaults); `origin` stands in for the file name in messages.
  static YamlMap load_text(const std::string& text, const std::string& origin);

  double number(const std::string& key, const Range& range);
  long integer(const std::string& key, long min, long max);
  bool boolean(const std::string& key);
  std::string text(const std::string& key);
  std::string choice(const std::string& key, std::initializer_list<const char*> allowed);
  YamlMap map(const std::string& key);
  bool has(const std::string& key) const;

  // Rejects every key of this mapping that no accessor asked for. Call once all keys are read.
  void finish() const;

  // An error located at `key` of this mapping (for consistency checks across keys).
  ConfigError error(const std::string& key, const std::string& problem) const;

  const std::string& file() const { return *file_; }
  std::string full_key(const std::string& key) const;

 private:
  YamlMap(YAML::Node node, std::shared_ptr<const std::string> file, std::string prefix);
  static YamlMap from_root(const YAML::Node& root, const std::string& origin);
  YAML::Node scalar(const std::string& key);
  int line_of(const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string prefix_;
  std::set<std::string> used_;
};

}  // namespace afsd::config
