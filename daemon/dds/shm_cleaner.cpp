#include "daemon/dds/shm_cleaner.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <optional>
#include <string_view>
#include <system_error>
#include <vector>

namespace afsd::dds {

namespace {

struct LockName {
  std::string owner;  // the segment or port file the lock belongs to
  bool port = false;
};

// "fastrtps_<16 of [0-9a-z]>_el|_sl" (a segment) or "fastrtps_port<1..5 digits>_el|_sl" (a port, with
// a "sem.<port>_mutex" beside it); anything else is not Fast DDS's lock file. (Parsed by hand: GCC
// 12 warns falsely inside std::regex under the sanitizer build.)
std::optional<LockName> parse_lock_name(std::string_view name) {
  constexpr std::string_view kPrefix = "fastrtps_";
  if (name.size() <= kPrefix.size() + 3 || !name.starts_with(kPrefix)) return std::nullopt;
  if (!name.ends_with("_el") && !name.ends_with("_sl")) return std::nullopt;
  const std::string_view owner = name.substr(0, name.size() - 3);
  const std::string_view id = owner.substr(kPrefix.size());
  const auto all = [](std::string_view text, auto predicate) {
    return std::all_of(text.begin(), text.end(), [&](char c) { return predicate(static_cast<unsigned char>(c)); });
  };
  if (id.size() == 16 && all(id, [](unsigned char c) { return std::isdigit(c) || std::islower(c); })) {
    return LockName{std::string(owner), false};
  }
  const std::string_view digits = id.starts_with("port") ? id.substr(4) : std::string_view{};
  if (!digits.empty() && digits.size() <= 5 && all(digits, [](unsigned char c) { return std::isdigit(c); })) {
    return LockName{std::string(owner), true};
  }
  return std::nullopt;
}

// True when nobody holds the lock (we could take it). A file we cannot open is treated as in use.
bool lock_is_free(const std::filesystem::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);  // closing also releases the lock we may have taken
  return free;
}

void remove_quietly(const std::filesystem::path& file) {
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
}

}  // namespace

ShmCleanResult clean_stale_shm_files(const std::filesystem::path& dir) {
  ShmCleanResult result;
  std::error_code error;
  std::filesystem::directory_iterator it(dir, error);
  if (error) return result;
  // Listed first, removed after: removing while iterating leaves the iteration unspecified.
  std::vector<std::pair<std::string, LockName>> locks;
  for (const auto& entry : it) {
    std::string name = entry.path().filename().string();
    if (auto lock = parse_lock_name(name)) locks.emplace_back(std::move(name), std::move(*lock));
  }
  for (const auto& [name, lock] : locks) {
    if (!lock_is_free(dir / name)) {
      ++result.in_use;
      continue;
    }
    remove_quietly(dir / name);
    remove_quietly(dir / lock.owner);
    if (lock.port) {
      remove_quietly(dir / ("sem." + lock.owner + "_mutex"));
      ++result.stale_ports_removed;
    } else {
      ++result.stale_segments_removed;
    }
  }
  return result;
}

}  // namespace afsd::dds
