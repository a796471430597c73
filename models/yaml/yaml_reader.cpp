#include "models/yaml/yaml_reader.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace afsd::config {

namespace {

std::string format_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string locate(const std::string& file, int line, const std::string& key, const std::string& problem) {
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on chained operator+ here.
  std::string message = file;
  if (line > 0) message.append(":").append(std::to_string(line));
  message.append(": ");
  if (!key.empty()) message.append(key).append(": ");
  message.append(problem);
  return message;
}

// yaml-cpp keeps every entry of a mapping, and node[key] finds the first: a key given twice would
// silently keep the value the engineer did not edit last. So the whole document is checked once,
// at load, and the second occurrence is an error naming both lines. `visited` holds the positions
// of the collections already checked: an alias refers to its anchor's node, and checking that
// again for every alias would take exponential time on nested aliases.
void refuse_duplicate_keys(const YAML::Node& node, const std::string& file, const std::string& prefix,
                           std::set<int>& visited) {
  if (!node.IsMap() && !node.IsSequence()) return;
  if (!visited.insert(node.Mark().pos).second) return;
  if (node.IsSequence()) {
    std::size_t index = 0;
    for (const auto& element : node) {
      refuse_duplicate_keys(element, file, prefix + "[" + std::to_string(index++) + "]", visited);
    }
    return;
  }
  std::map<std::string, int> first_line;
  for (const auto& entry : node) {
    if (!entry.first.IsScalar()) continue;  // a complex key: finish() refuses it as unknown
    const std::string& key = entry.first.Scalar();
    const std::string full = prefix.empty() ? key : prefix + "." + key;
    const int line = entry.first.Mark().line + 1;
    const auto [it, inserted] = first_line.emplace(key, line);
    if (!inserted) {
      throw ConfigError(file, line, full,
                        "given twice: first at " + file + ":" + std::to_string(it->second) + ", again at " + file +
                            ":" + std::to_string(line) + "; keep one");
    }
    refuse_duplicate_keys(entry.second, file, full, visited);
  }
}

// A quoted scalar ("0.2", '0.2') or one tagged !!str is text, whatever it looks like: where a
// number or a boolean belongs it is refused, not converted (yaml-cpp's as<double>() would take it).
bool is_text(const YAML::Node& value) { return value.Tag() == "!" || value.Tag() == "tag:yaml.org,2002:str"; }

}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string key, const std::string& problem)
    : std::runtime_error(locate(file, line, key, problem)), file_(std::move(file)), line_(line), key_(std::move(key)) {}

bool parse_number_text(const std::string& text, double& value) {
  std::size_t used = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size() && std::isfinite(value);
}

std::string Range::describe() const {
  std::string unit_suffix = unit[0] ? std::string(" ") + unit : "";
  return "allowed " + format_number(min) + (min_exclusive ? " < value <= " : " <= value <= ") + format_number(max) +
         unit_suffix;
}

YamlMap::YamlMap(YAML::Node node, std::shared_ptr<const std::string> file, std::string prefix)
    : node_(std::move(node)), file_(std::move(file)), prefix_(std::move(prefix)) {}

YamlMap YamlMap::from_root(const YAML::Node& root, const std::string& origin) {
  auto file = std::make_shared<const std::string>(origin);
  if (!root.IsMap()) throw ConfigError(origin, root.Mark().line + 1, "", "the top level must be a mapping of keys");
  std::set<int> visited;
  refuse_duplicate_keys(root, origin, "", visited);
  return YamlMap(root, file, "");
}

YamlMap YamlMap::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, "", "cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return load_text(text.str(), path);
}

YamlMap YamlMap::load_text(const std::string& text, const std::string& origin) {
  try {
    return from_root(YAML::Load(text), origin);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(origin, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
}

std::string YamlMap::full_key(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

bool YamlMap::has(const std::string& key) const { return static_cast<bool>(node_[key]); }

int YamlMap::line_of(const std::string& key) const {
  for (const auto& entry : node_) {
    if (entry.first.Scalar() == key) return entry.first.Mark().line + 1;
  }
  return node_.Mark().line + 1;
}

ConfigError YamlMap::error(const std::string& key, const std::string& problem) const {
  return ConfigError(*file_, line_of(key), full_key(key), problem);
}

YAML::Node YamlMap::scalar(const std::string& key) {
  const YAML::Node value = node_[key];
  if (!value) throw ConfigError(*file_, node_.Mark().line + 1, full_key(key), "missing key");
  used_.insert(key);
  if (!value.IsScalar()) throw error(key, "must be a single value, not a list or mapping");
  return value;
}

double YamlMap::number(const std::string& key, const Range& range) {
  const YAML::Node value = scalar(key);
  if (is_text(value)) {
    throw error(
        key, "\"" + value.Scalar() + "\" is quoted text, not a number (write it without quotes); " + range.describe());
  }
  double v = 0.0;
  try {
    v = value.as<double>();
  } catch (const YAML::BadConversion&) {
    throw error(key, "'" + value.Scalar() + "' is not a number; " + range.describe());
  }
  if (!std::isfinite(v) || !range.contains(v)) {
    throw error(key, format_number(v) + " is out of range; " + range.describe());
  }
  return v;
}

long YamlMap::integer(const std::string& key, long min, long max) {
  const YAML::Node value = scalar(key);
  const std::string allowed = "allowed " + std::to_string(min) + " <= value <= " + std::to_string(max);
  if (is_text(value)) {
    throw error(key, "\"" + value.Scalar() + "\" is quoted text, not an integer (write it without quotes); " + allowed);
  }
  long v = 0;
  try {
    v = value.as<long>();
  } catch (const YAML::BadConversion&) {
    throw error(key, "'" + value.Scalar() + "' is not an integer; " + allowed);
  }
  if (v < min || v > max) throw error(key, std::to_string(v) + " is out of range; " + allowed);
  return v;
}

bool YamlMap::boolean(const std::string& key) {
  const YAML::Node value = scalar(key);
  if (is_text(value)) {
    throw error(key, "\"" + value.Scalar() +
                         "\" is quoted text, not a boolean (write it without quotes); allowed true or false");
  }
  try {
    return value.as<bool>();
  } catch (const YAML::BadConversion&) {
    throw error(key, "'" + value.Scalar() + "' is not a boolean; allowed true or false");
  }
}

std::string YamlMap::text(const std::string& key) {
  const YAML::Node value = scalar(key);
  if (value.Scalar().empty()) throw error(key, "must not be empty");
  return value.Scalar();
}

std::string YamlMap::choice(const std::string& key, std::initializer_list<const char*> allowed) {
  const std::string v = text(key);
  std::string list;
  for (const char* option : allowed) {
    if (v == option) return v;
    list += (list.empty() ? "" : ", ") + std::string(option);
  }
  throw error(key, "'" + v + "' is not one of: " + list);
}

YamlMap YamlMap::map(const std::string& key) {
  const YAML::Node value = node_[key];
  if (!value) throw ConfigError(*file_, node_.Mark().line + 1, full_key(key), "missing section");
  used_.insert(key);
  if (!value.IsMap()) throw error(key, "must be a mapping of keys");
  return YamlMap(value, file_, full_key(key));
}

void YamlMap::finish() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();
    if (used_.count(key) == 0) {
      std::string known;
      for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
      throw ConfigError(*file_, entry.first.Mark().line + 1, full_key(key), "unknown key; known keys here: " + known);
    }
  }
}

}  // namespace afsd::config
