// The loop's alarm book: numbers and publishes every alarm, keeps the active ones for acknowledge
// and clear (docs/alarms.md). Loop thread only; fixed capacity, no allocation: when the table is
// full the oldest entry is forgotten.
#pragma once

#include <array>
#include <cstdint>

#include "daemon/alarm_codes.hpp"
#include "daemon/dds/dds_bridge.hpp"
#include "daemon/loop_log.hpp"
#include "daemon/recorder/event_log.hpp"

namespace afsd::daemon {

class AlarmBook {
 public:
  // The bridge and the log must outlive the book.
  AlarmBook(dds::DdsBridge& bridge, LoopLog& log) : bridge_(bridge), log_(log) {}

  // Formats, then emits one alarm.
  [[gnu::format(printf, 6, 7)]] void raise(dds::AlarmSeverity severity, std::uint32_t code, const char* source,
                                           const char* field, const char* format, ...) noexcept;
  // Numbers, publishes, tracks (unless info) and logs one alarm; an info alarm is never active.
  void emit(dds::AlarmSample& alarm) noexcept;
  // Publishes "cleared" for the active alarm of `code` from `source`, if there is one.
  void clear(std::uint32_t code, const char* source) noexcept;
  // Clears every active alarm of `code`; code 0: all of them.
  void acknowledge(std::uint32_t code) noexcept;
  // Setup: every alarm published (raised and cleared) goes to the event log too; null: none.
  void record_to(recorder::EventLog* events) noexcept { events_ = events; }
  // Warnings and worse raised so far.
  std::uint64_t raised() const noexcept { return raised_; }

 private:
  struct ActiveAlarm {
    std::uint32_t code = 0;  // 0: a free slot
    dds::FixedText<32> source;
  };

  dds::DdsBridge& bridge_;
  LoopLog& log_;
  std::array<ActiveAlarm, 32> active_{};
  std::uint64_t next_alarm_id_ = 1;
  std::uint64_t raised_ = 0;
  recorder::EventLog* events_ = nullptr;

  void publish(const dds::AlarmSample& alarm) noexcept;
};

}  // namespace afsd::daemon
