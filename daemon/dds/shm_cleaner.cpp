#include "daemon/dds/shm_cleaner.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <regex>
#include <system_error>
#include <vector>

namespace afsd::dds {

namespace {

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
  // fastrtps_<16 characters>: a segment; fastrtps_port<number>: a port (with a "sem.<port>_mutex").
  static const std::regex kLockName("^(fastrtps_(?:[0-9a-z]{16}|(port)[0-9]{1,5}))_(?:el|sl)$");
  ShmCleanResult result;
  std::error_code error;
  std::filesystem::directory_iterator it(dir, error);
  if (error) return result;
  // Listed first, removed after: removing while iterating leaves the iteration unspecified.
  std::vector<std::string> lock_names;
  for (const auto& entry : it) {
    std::string name = entry.path().filename().string();
    if (std::regex_match(name, kLockName)) lock_names.push_back(std::move(name));
  }
  for (const std::string& name : lock_names) {
    std::smatch match;
    std::regex_match(name, match, kLockName);
    if (!lock_is_free(dir / name)) {
      ++result.in_use;
      continue;
    }
    const std::string owner = match[1].str();
    remove_quietly(dir / name);
    remove_quietly(dir / owner);
    if (match[2].matched) {
      remove_quietly(dir / ("sem." + owner + "_mutex"));
      ++result.stale_ports_removed;
    } else {
      ++result.stale_segments_removed;
    }
  }
  return result;
}

}  // namespace afsd::dds
