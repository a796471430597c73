#include "daemon/rt/realtime_setup.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace afsd::rt {

bool map_large_blocks_apart() {
  // Setting M_MMAP_THRESHOLD also ends glibc's dynamic adjustment of it (mallopt(3)).
  return mallopt(M_MMAP_THRESHOLD, static_cast<int>(kOwnMappingBytes)) == 1;
}

bool set_default_thread_stack() {
  pthread_attr_t attributes;
  if (pthread_attr_init(&attributes) != 0) return false;
  const bool set =
      pthread_attr_setstacksize(&attributes, kThreadStackBytes) == 0 && pthread_setattr_default_np(&attributes) == 0;
  pthread_attr_destroy(&attributes);
  return set;
}

bool lock_memory(std::string& warning) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return true;
  warning = std::string("mlockall failed (") + std::strerror(errno) +
            "): pages may be swapped out; raise LimitMEMLOCK or run with CAP_IPC_LOCK";
  return false;
}

__attribute__((noinline)) void prefault_stack() {
  // One frame of kPrefaultStackBytes, written through a volatile pointer so the writes stay.
  unsigned char frame[kPrefaultStackBytes];
  volatile unsigned char* touch = frame;
  for (std::size_t i = 0; i < kPrefaultStackBytes; i += 4096) touch[i] = 0;
}

bool make_thread_fifo(int priority, std::string& warning) {
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) return true;
  warning = std::string("SCHED_FIFO priority ") + std::to_string(priority) + " refused (" + std::strerror(rc) +
            "): the loop runs under normal scheduling; grant LimitRTPRIO or CAP_SYS_NICE";
  return false;
}

std::string make_thread_background() {
  sched_param param{};
  const int idle_error = pthread_setschedparam(pthread_self(), SCHED_IDLE, &param);
  if (idle_error == 0) return "SCHED_IDLE";
  // Linux keeps the nice value per thread: this lowers only the calling thread.
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  if (setpriority(PRIO_PROCESS, tid, 19) == 0) {
    return std::string("nice 19 (SCHED_IDLE refused: ") + std::strerror(idle_error) + ")";
  }
  return std::string("normal priority (SCHED_IDLE refused: ") + std::strerror(idle_error) +
         ", nice 19 refused: " + std::strerror(errno) + ")";
}

}  // namespace afsd::rt
