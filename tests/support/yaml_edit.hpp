// Edits of YAML files through their parsed nodes, so that no test depends on the spacing, comments
// or line layout of the shipped config/afsd-feeder.yaml and config/powders/*.yaml: a test names the
// key ("control.loop_rate_hz") and the value, and the edited document is written back out as YAML.
#pragma once

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

namespace afsd::test {

// The parts of a dotted key: "drives.screw.node_id" -> {"drives", "screw", "node_id"}.
inline std::vector<std::string> key_parts(const std::string& dotted_key) {
  std::vector<std::string> parts;
  std::string::size_type begin = 0;
  for (auto dot = dotted_key.find('.'); dot != std::string::npos; dot = dotted_key.find('.', begin)) {
    parts.push_back(dotted_key.substr(begin, dot - begin));
    begin = dot + 1;
  }
  parts.push_back(dotted_key.substr(begin));
  return parts;
}

// A test's value as a YAML node: a number as the shortest text that reads back as the same value
// (0.4, not 0.40000000000000002), a bool as true/false, text parsed as YAML (so "[1, 2]" is a list
// and "three" or a path a plain scalar), a node as it is.
template <typename T>
YAML::Node yaml_value(const T& value) {
  if constexpr (std::is_same_v<T, YAML::Node>) {
    return value;
  } else if constexpr (std::is_same_v<T, bool>) {
    return YAML::Node(value ? "true" : "false");
  } else if constexpr (std::is_arithmetic_v<T>) {
    char text[64];
    const auto end = std::to_chars(text, text + sizeof text, value).ptr;
    return YAML::Node(std::string(text, end));
  } else {
    return YAML::Load(std::string(value));
  }
}

// The node at `parts[from...]` below `node`, creating the maps on the way. Recursion rather than
// a loop: assigning a yaml-cpp Node to another assigns the value, not the reference.
inline void set_key(YAML::Node node, const std::vector<std::string>& parts, std::size_t from, const YAML::Node& value) {
  if (from + 1 == parts.size()) {
    node[parts[from]] = value;
    return;
  }
  set_key(node[parts[from]], parts, from + 1, value);
}

// Sets `dotted_key` of `root` to `value`; a key the document lacks is added (the loader refuses a
// misspelt one as unknown, so a typo in a test still fails).
template <typename T>
void set_key(YAML::Node root, const std::string& dotted_key, const T& value) {
  set_key(root, key_parts(dotted_key), 0, yaml_value(value));
}

// Removes `dotted_key` (a value or a whole section) from `root`; fails the test when it is absent.
inline void erase_key(const YAML::Node& root, const std::string& dotted_key) {
  const auto parts = key_parts(dotted_key);
  YAML::Node parent = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!parent.IsMap() || !parent[parts[i]]) {
      ADD_FAILURE() << "no key " << dotted_key << " to remove";
      return;
    }
    parent.reset(parent[parts[i]]);
  }
  if (!parent.IsMap() || !parent.remove(parts.back())) ADD_FAILURE() << "no key " << dotted_key << " to remove";
}

inline void write_yaml(const std::filesystem::path& file, const YAML::Node& root) {
  std::ofstream(file) << YAML::Dump(root) << "\n";
}

// Edits one key of a YAML file in place: parse, set, write back.
template <typename T>
void set_in_file(const std::filesystem::path& file, const std::string& dotted_key, const T& value) {
  YAML::Node root = YAML::LoadFile(file.string());
  set_key(root, dotted_key, value);
  write_yaml(file, root);
}

inline void erase_in_file(const std::filesystem::path& file, const std::string& dotted_key) {
  YAML::Node root = YAML::LoadFile(file.string());
  erase_key(root, dotted_key);
  write_yaml(file, root);
}

// The 1-based line of `dotted_key` in `file`, as the loader's errors report it (the line of the
// key); -1 (and a test failure) when the file has no such key.
inline int line_of_key(const std::filesystem::path& file, const std::string& dotted_key) {
  YAML::Node node = YAML::LoadFile(file.string());
  int line = -1;
  for (const auto& part : key_parts(dotted_key)) {
    line = -1;
    if (node.IsMap()) {
      for (const auto& entry : node) {
        if (entry.first.Scalar() != part) continue;
        line = entry.first.Mark().line + 1;
        node.reset(entry.second);
        break;
      }
    }
    if (line < 0) {
      ADD_FAILURE() << file << " has no key " << dotted_key;
      return -1;
    }
  }
  return line;
}

// The shipped config/afsd-feeder.yaml, parsed.
inline YAML::Node shipped_config_yaml() {
  return YAML::LoadFile((std::filesystem::path(AFSD_SOURCE_DIR) / "config" / "afsd-feeder.yaml").string());
}

}  // namespace afsd::test
