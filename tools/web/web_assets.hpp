// The page's files (tools/web/assets/), compiled in at build time by cmake/EmbedFiles.cmake.
#pragma once

#include <string_view>
#include <vector>

namespace afsd::web {

struct Asset {
  std::string_view name;  // the file name: "index.html", "app.js", ...
  std::string_view bytes;
};

const std::vector<Asset>& assets();

}  // namespace afsd::web
