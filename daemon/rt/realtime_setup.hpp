// Process and thread set-up for real-time work: lock memory (mlockall), prefault the stack, and
// SCHED_FIFO when the process is allowed it. Each step reports what it achieved so the daemon can
// say so, and falls back instead of failing (a laptop without RT rights still runs the loop).
#pragma once

#include <cstddef>
#include <string>

namespace afsd::rt {

struct RealtimeReport {
  bool memory_locked = false;
  bool fifo = false;
  int priority = 0;
  std::string warnings;  // empty when everything was granted
  const char* policy_name() const { return fifo ? "SCHED_FIFO" : "SCHED_OTHER"; }
};

// Locks current and future pages in RAM (call once, before starting threads).
bool lock_memory(std::string& warning);

// Blocks from kOwnMappingBytes up get a mapping of their own, unmapped when freed. Under
// mlockall(MCL_FUTURE) memory freed inside a malloc arena stays resident for good (glibc gives it
// back with madvise(MADV_DONTNEED), which Linux refuses on locked pages), and glibc's sliding mmap
// threshold moves every block size it has once freed into the arenas: the DEM thread's engine,
// built and freed at each operating point, left its peak in RSS (14 MB more after one point of the
// soak, all of it free). Fixing the threshold keeps it where munmap can give it back. Call before
// starting threads.
inline constexpr std::size_t kOwnMappingBytes = std::size_t{64} * 1024;
bool map_large_blocks_apart();

// Stack of every thread started afterwards, ours and the libraries' (Fast DDS starts a dozen). Under
// mlockall(MCL_FUTURE) a thread's whole stack is resident from its start, and glibc's default is
// RLIMIT_STACK (8 MiB): the daemon's 15 threads (DEM off) held 120 MiB of locked stack, which starved the
// 256 MiB User-Mode Linux guest of the HIL tests. 2 MiB is four times macOS's 512 KiB for
// secondary threads, on which Fast DDS, spdlog and yaml-cpp run, and eight times the loop's
// prefaulted stack. Call before starting threads.
inline constexpr std::size_t kThreadStackBytes = std::size_t{2} << 20;
bool set_default_thread_stack();

// Stack the loop may use without a page fault once prefault_stack() has run on its thread.
inline constexpr std::size_t kPrefaultStackBytes = std::size_t{256} * 1024;

// Touches kPrefaultStackBytes of the calling thread's stack (with memory locked, they stay).
void prefault_stack();

// Moves the calling thread to SCHED_FIFO at `priority` (1..99) if permitted.
bool make_thread_fifo(int priority, std::string& warning);

// Lowest priority for background work (the DEM thread): SCHED_IDLE, else nice 19. Threads the caller
// starts afterwards inherit it. Returns what was granted, for the log ("SCHED_IDLE", "nice 19 (...)").
std::string make_thread_background();

}  // namespace afsd::rt
