// The configuration reference (docs/configuration.md) against the shipped config/afsd-feeder.yaml, so
// the two cannot drift: the test fails naming every key that is in one and not the other.
//
// Keys of the YAML file: every mapping entry whose value is a scalar, named by its full path
// (`rig.gap_mm`, `drives.screw.node_id`, `powder`); entries that open a section are not keys. A key the
// file shows commented out, a comment line `# key: value` (key in lower snake case, a value after it)
// at the indentation of the section's keys, counts as a key of that section: it is an optional key
// the file documents (`# cache_dir: ...` in dem: is `dem.cache_dir`). Other comments are prose.
// Keys of the document: every `backquoted` name in the first column of the table under the heading
// "## Keys of config/afsd-feeder.yaml", up to the next heading; each is a full path, no wildcards.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = AFSD_SOURCE_DIR;

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << "cannot read " << file;
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The scalar keys of a block-style YAML mapping file, as full dotted paths, by indentation.
std::set<std::string> yaml_keys(const std::vector<std::string>& lines) {
  static const std::regex entry(R"re(^( *)([A-Za-z_][A-Za-z0-9_]*):(\s*)(.*)$)re");
  static const std::regex commented(R"re(^( *)# ?([a-z][a-z0-9_]*): +\S.*$)re");
  struct Open {
    std::size_t indent;
    std::string name;
  };
  std::vector<Open> sections;  // the sections enclosing the present line, outermost first
  auto path_at = [&](std::size_t indent, const std::string& name) {
    while (!sections.empty() && sections.back().indent >= indent) sections.pop_back();
    std::string path;
    for (const Open& s : sections) path += s.name + ".";
    return path + name;
  };
  std::set<std::string> keys;
  std::smatch m;
  for (const std::string& line : lines) {
    if (std::regex_match(line, m, entry)) {
      const std::size_t indent = m[1].length();
      const std::string value = m[4];
      const std::string path = path_at(indent, m[2]);
      if (value.empty() || value.starts_with("#")) {
        sections.push_back({indent, m[2]});
      } else {
        keys.insert(path);
      }
    } else if (std::regex_match(line, m, commented)) {
      // A commented-out key belongs to the section whose keys sit at its indentation.
      keys.insert(path_at(m[1].length(), m[2]));
    }
  }
  return keys;
}

// The backquoted names in the first column of the key table of docs/configuration.md.
std::set<std::string> documented_keys(const std::vector<std::string>& lines) {
  static const std::regex quoted("`([^`]+)`");
  std::set<std::string> keys;
  bool in_section = false;
  for (const std::string& line : lines) {
    if (line.starts_with("#")) {
      in_section = line == "## Keys of config/afsd-feeder.yaml";
      continue;
    }
    if (!in_section || !line.starts_with("|")) continue;
    const std::size_t end = line.find('|', 1);
    const std::string first = line.substr(1, end == std::string::npos ? std::string::npos : end - 1);
    for (auto it = std::sregex_iterator(first.begin(), first.end(), quoted); it != std::sregex_iterator(); ++it) {
      keys.insert((*it)[1]);
    }
  }
  return keys;
}

TEST(ConfigDocs, YamlKeysReadByIndentationAndCommentedOutKeysCount) {
  const std::set<std::string> keys = yaml_keys({
      "# A comment: not a key",
      "rig:",
      "  # Prose about the rig: not a key",
      "  gap_mm: 3.0   # delta",
      "powder: A",
      "drives:",
      "  screw:",
      "    node_id: 1",
      "  traverse:  # the traverse",
      "    node_id: 2",
      "dem:",
      "  mode: thread",
      "  # cache_dir: /var/cache/afsd-feeder   # settled beds",
  });
  EXPECT_EQ(keys, (std::set<std::string>{"rig.gap_mm", "powder", "drives.screw.node_id", "drives.traverse.node_id",
                                         "dem.mode", "dem.cache_dir"}));
}

TEST(ConfigDocs, DocumentedKeysAreTheFirstColumnOfTheKeyTable) {
  const std::set<std::string> keys = documented_keys({
      "# Configuration reference",
      "| `outside.key` | x | before the section |",
      "## Keys of config/afsd-feeder.yaml",
      "| key | unit / allowed | meaning |",
      "|---|---|---|",
      "| `rig.gap_mm` | 0 < x ≤ 50 mm, > powder `d50_mm` | δ |",
      "| `jam.reverse_rpm`, `jam.reverse_angle_deg` | rpm; ° | clearing |",
      "## Powder files",
      "| `density_kg_m3` | kg/m³ | ρ_p |",
  });
  EXPECT_EQ(keys, (std::set<std::string>{"rig.gap_mm", "jam.reverse_rpm", "jam.reverse_angle_deg"}));
}

TEST(ConfigDocs, KeyTableMatchesShippedConfig) {
  const std::set<std::string> in_yaml = yaml_keys(lines_of(kSource / "config" / "afsd-feeder.yaml"));
  const std::set<std::string> in_docs = documented_keys(lines_of(kSource / "docs" / "configuration.md"));
  ASSERT_GT(in_yaml.size(), 50u) << "too few keys read from config/afsd-feeder.yaml";
  ASSERT_GT(in_docs.size(), 50u) << "too few keys read from docs/configuration.md";
  for (const std::string& key : in_yaml) {
    EXPECT_TRUE(in_docs.contains(key)) << key << ": in config/afsd-feeder.yaml, missing from docs/configuration.md";
  }
  for (const std::string& key : in_docs) {
    EXPECT_TRUE(in_yaml.contains(key)) << key << ": in docs/configuration.md, not in config/afsd-feeder.yaml";
  }
}

}  // namespace
