// The loop's log lines: formatted on the loop thread into a wait-free queue, written out by the
// main thread (the loop never logs itself). A full queue drops the line.
#pragma once

#include <cstdarg>
#include <cstdint>

#include "daemon/rt/spsc_queue.hpp"
#include "dds/samples.hpp"

namespace afsd::daemon {

// A line for the daemon's log, written by the main thread.
struct LogEvent {
  enum class Level : std::uint8_t { kInfo, kWarning, kError } level = Level::kInfo;
  dds::FixedText<224> text;
};

class LoopLog {
 public:
  [[gnu::format(printf, 3, 4)]] void line(LogEvent::Level level, const char* format, ...) noexcept {
    LogEvent e;
    e.level = level;
    va_list args;
    va_start(args, format);
    e.text.vformat(format, args);
    va_end(args);
    queue_.try_push(e);
  }
  bool pop(LogEvent& event) noexcept { return queue_.try_pop(event); }

 private:
  rt::SpscQueue<LogEvent, 256> queue_;
};

}  // namespace afsd::daemon
