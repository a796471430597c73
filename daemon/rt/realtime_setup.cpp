#include "daemon/rt/realtime_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace afsd::rt {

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

void make_thread_background() {
  sched_param param{};
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &param) != 0) {
    setpriority(PRIO_PROCESS, 0, 19);
  }
}

}  // namespace afsd::rt
