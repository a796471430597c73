#include "daemon/alarm_book.hpp"

#include <string_view>

#include "daemon/recorder/time_text.hpp"

namespace afsd::daemon {

void AlarmBook::raise(dds::AlarmSeverity severity, std::uint32_t code, const char* source, const char* field,
                      const char* format, ...) noexcept {
  dds::AlarmSample a;
  a.severity = severity;
  a.code = code;
  a.source.set(source);
  a.field.set(field);
  va_list args;
  va_start(args, format);
  a.message.vformat(format, args);
  va_end(args);
  emit(a);
}

void AlarmBook::emit(dds::AlarmSample& a) noexcept {
  a.alarm_id = next_alarm_id_++;
  a.active = a.severity != dds::AlarmSeverity::kInfo;
  if (a.severity >= dds::AlarmSeverity::kWarning) ++raised_;
  publish(a);
  if (a.active) {
    ActiveAlarm* slot = &active_[a.alarm_id % active_.size()];
    for (auto& existing : active_) {
      if (existing.code == a.code && existing.source.view() == a.source.view()) slot = &existing;
    }
    slot->code = a.code;
    slot->source = a.source;
  }
  log_.alarm(a);
}

void AlarmBook::clear(std::uint32_t code, const char* source) noexcept {
  for (auto& a : active_) {
    if (a.code != code || a.source.view() != std::string_view(source)) continue;
    dds::AlarmSample cleared;
    cleared.alarm_id = next_alarm_id_++;
    cleared.severity = dds::AlarmSeverity::kInfo;
    cleared.code = code;
    cleared.source = a.source;
    cleared.message.set("cleared");
    cleared.active = false;
    publish(cleared);
    a.code = 0;
  }
}

void AlarmBook::publish(const dds::AlarmSample& alarm) noexcept {
  bridge_.push_alarm(alarm);
  if (events_ != nullptr) events_->push(recorder::LoopEvent{recorder::realtime_ns(), recorder::AlarmEvent{alarm}});
}

void AlarmBook::acknowledge(std::uint32_t code) noexcept {
  for (auto& a : active_) {
    if (a.code != 0 && (code == 0 || a.code == code)) clear(a.code, a.source.data);
  }
}

}  // namespace afsd::daemon
