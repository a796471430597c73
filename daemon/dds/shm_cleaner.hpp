// Removes the shared-memory files Fast DDS leaves in /dev/shm when a participant dies without
// cleaning up (a crash, SIGKILL, a watchdog restart). The same rule as `fastdds shm clean` (Debian's
// fastdds-tools): every segment or port has a lock file "<name>_el" (or "_sl") that a live owner holds
// with flock(); a lock we can take ourselves belongs to nobody, so its files are stale.
#pragma once

#include <filesystem>

namespace afsd::dds {

struct ShmCleanResult {
  int stale_segments_removed = 0;
  int stale_ports_removed = 0;
  int in_use = 0;  // lock files held by a live process, left alone
};

// Run before this process creates its own participant. Like `fastdds shm clean`, it can race with
// another Fast DDS process starting at the same instant (between creating a lock file and locking
// it); the daemon runs it once at start, where that is rare. `dir` is /dev/shm on Linux; tests pass a
// temporary directory. A missing directory cleans nothing.
ShmCleanResult clean_stale_shm_files(const std::filesystem::path& dir = "/dev/shm");

}  // namespace afsd::dds
