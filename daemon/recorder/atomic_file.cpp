#include "daemon/recorder/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace afsd::recorder {

namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& path) {
  throw std::runtime_error(what + " " + path.string() + ": " + std::strerror(errno));
}

}  // namespace

void write_file_synced(const std::filesystem::path& path, const std::function<void(std::FILE*)>& fill) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) fail("cannot create", path);
  fill(out);
  const bool ok = std::fflush(out) == 0 && ::fsync(fileno(out)) == 0 && std::ferror(out) == 0;
  const int saved = errno;
  std::fclose(out);
  errno = saved;
  if (!ok) fail("cannot write", path);
}

void sync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail("cannot open", dir);
  const bool ok = ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  errno = saved;
  if (!ok) fail("cannot fsync", dir);
}

void publish_directory(const std::filesystem::path& from, const std::filesystem::path& to) {
  sync_directory(from);
  if (::rename(from.c_str(), to.c_str()) != 0) fail("cannot rename " + from.string() + " to", to);
  sync_directory(to.parent_path());
}

}  // namespace afsd::recorder
