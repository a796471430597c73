// The layers' include rules, read from the source tree: models/ includes only models/, and the
// CANopen layer (drivers/can, canopen, ds402, asda_a2) only itself, so neither can come to depend
// on the configuration, the daemon or (for the CANopen layer) the models.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = AFSD_SOURCE_DIR;

struct Include {
  std::string file;  // relative to the source root
  int line;
  std::string target;  // as written between the quotes
};

// Every #include "..." of the C++ files under `folder` (relative to the source root).
std::vector<Include> quoted_includes(const std::string& folder) {
  static const std::regex include(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<Include> out;
  for (const auto& entry : fs::recursive_directory_iterator(kSource / folder)) {
    const auto ext = entry.path().extension();
    if (!entry.is_regular_file() || (ext != ".hpp" && ext != ".cpp")) continue;
    std::ifstream in(entry.path());
    std::string text;
    std::smatch m;
    for (int n = 1; std::getline(in, text); ++n) {
      if (std::regex_search(text, m, include)) out.push_back({fs::relative(entry.path(), kSource).string(), n, m[1]});
    }
  }
  return out;
}

bool starts_with_any(const std::string& s, const std::vector<std::string>& prefixes) {
  for (const auto& p : prefixes) {
    if (s.starts_with(p)) return true;
  }
  return false;
}

// Fails for every include of a file under `folders` that is outside `allowed`.
void expect_includes_within(const std::vector<std::string>& folders, const std::vector<std::string>& allowed) {
  std::size_t seen = 0;
  for (const auto& folder : folders) {
    for (const Include& inc : quoted_includes(folder)) {
      ++seen;
      EXPECT_TRUE(starts_with_any(inc.target, allowed))
          << inc.file << ":" << inc.line << ": includes \"" << inc.target << "\"";
    }
  }
  EXPECT_GT(seen, 0u) << "no includes found: is AFSD_SOURCE_DIR the source root?";
}

TEST(Layering, ModelsIncludeOnlyModels) { expect_includes_within({"models"}, {"models/"}); }

TEST(Layering, CanopenLayerIncludesOnlyItself) {
  const std::vector<std::string> layer{"drivers/can/", "drivers/canopen/", "drivers/ds402/", "drivers/asda_a2/"};
  expect_includes_within({"drivers/can", "drivers/canopen", "drivers/ds402", "drivers/asda_a2"}, layer);
}

}  // namespace
