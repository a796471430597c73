// The loop's log lines: formatted on the loop thread into a wait-free queue, written out by the
// main thread (the loop never logs itself). A full queue drops the line.
#pragma once

#include <cstdarg>
#include <cstdint>

#include "daemon/rt/spsc_queue.hpp"
#include "dds/samples.hpp"

namespace afsd::daemon {

// A line for the daemon's log, written by the main thread. An alarm's line also carries the alarm
// (alarm_code non-zero), which goes to the journal as fields of its own (daemon/systemd/journal.hpp).
struct LogEvent {
  enum class Level : std::uint8_t { kInfo, kWarning, kError } level = Level::kInfo;
  dds::FixedText<224> text;
  std::uint32_t alarm_code = 0;
  dds::AlarmSeverity alarm_severity = dds::AlarmSeverity::kInfo;
  dds::FixedText<32> alarm_source;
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
  // The line of one alarm: its level from the severity, its text "alarm 0xCODE [source] message".
  void alarm(const dds::AlarmSample& a) noexcept {
    LogEvent e;
    e.level = a.severity >= dds::AlarmSeverity::kError     ? LogEvent::Level::kError
              : a.severity == dds::AlarmSeverity::kWarning ? LogEvent::Level::kWarning
                                                           : LogEvent::Level::kInfo;
    e.text.format("alarm 0x%04X [%s] %s", a.code, a.source.data, a.message.data);
    e.alarm_code = a.code;
    e.alarm_severity = a.severity;
    e.alarm_source = a.source;
    queue_.try_push(e);
  }
  bool pop(LogEvent& event) noexcept { return queue_.try_pop(event); }

 private:
  rt::SpscQueue<LogEvent, 256> queue_;
};

}  // namespace afsd::daemon
