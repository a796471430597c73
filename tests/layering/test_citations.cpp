// Code and documents cite only what a clone of this repository holds: no file of the source tree
// names the design brief or the shared folder the project was written beside (they are not in the
// repository); docs/architecture.md and the other docs/ files are what code cites instead. The tree
// is walked from the source root, skipping .git, build directories and the other ignored outputs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = AFSD_SOURCE_DIR;

// Built from pieces so this file does not contain them itself.
const std::vector<std::string>& outside_citations() {
  static const std::vector<std::string> names{
      std::string("DESIGN") + ".md",     std::string("../") + "shared",      std::string("/work/") + "shared",
      std::string("shared/") + "paper/", std::string("shared/") + "design/", std::string("shared/") + "bench/",
  };
  return names;
}

// Top-level entries that are not source: version control, build trees, run outputs (.gitignore).
bool skipped(const fs::path& relative) {
  const std::string top = relative.begin()->string();
  return top == ".git" || top == "build" || top.starts_with("build-") || top == "out" || top == "hil-logs" ||
         relative.filename() == "__pycache__";
}

struct Hit {
  std::string file;
  int line;
  std::string name;
};

std::vector<Hit> outside_citations_in_tree(std::size_t& files_read) {
  std::vector<Hit> hits;
  files_read = 0;
  for (auto it = fs::recursive_directory_iterator(kSource); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path relative = fs::relative(it->path(), kSource);
    if (skipped(relative)) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file()) continue;
    std::ifstream in(it->path(), std::ios::binary);
    ++files_read;
    std::string text;
    for (int n = 1; std::getline(in, text); ++n) {
      for (const std::string& name : outside_citations()) {
        if (text.find(name) != std::string::npos) hits.push_back({relative.string(), n, name});
      }
    }
  }
  return hits;
}

TEST(Citations, NoFileCitesWhatTheRepositoryDoesNotHold) {
  std::size_t files_read = 0;
  for (const Hit& hit : outside_citations_in_tree(files_read)) {
    ADD_FAILURE() << hit.file << ":" << hit.line << ": cites \"" << hit.name
                  << "\", which is not in the repository; cite docs/architecture.md or another docs/ file";
  }
  EXPECT_GT(files_read, 100u) << "too few files read: is AFSD_SOURCE_DIR the source root?";
}

}  // namespace
