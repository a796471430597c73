#include "daemon/can_watch.hpp"

#include <spdlog/spdlog.h>

namespace afsd::daemon {

namespace {

constexpr std::chrono::seconds kCountersPeriod{1};

}  // namespace

CanWatch::CanWatch(std::string interface, can::CanLink link, FeederLoop& loop, recorder::EventLog& events)
    : interface_(std::move(interface)), link_(std::move(link)), loop_(loop), events_(events) {
  report_.counters = link_.error_counters;
  report();
}

void CanWatch::report() { loop_.link_input().publish(report_); }

void CanWatch::poll(TimePoint now, can::BusState state, long bus_off_restart_ms) {
  if (link_.kind == "can" && now >= next_counters_) {
    next_counters_ = now + kCountersPeriod;
    try {
      report_.counters = can::read_can_link(interface_).error_counters;
      report();
    } catch (const can::CanError& e) {
      spdlog::warn("{}: error counters not read: {}", interface_, e.what());
    }
  }
  if (state != can::BusState::kBusOff) {
    bus_off_ = false;
    return;
  }
  if (!bus_off_) {
    bus_off_ = true;
    bus_off_since_ = now;
  }
  if (bus_off_restart_ms <= 0 || now - bus_off_since_ < std::chrono::milliseconds(bus_off_restart_ms)) return;
  bus_off_since_ = now;  // still bus-off after this one: the next waits as long again
  restart(bus_off_restart_ms);
}

void CanWatch::restart(long bus_off_restart_ms) {
  dds::AlarmSample alarm;
  alarm.code = alarm_code::kBusOffRestart;
  alarm.source.set("can");
  try {
    const std::string how = can::restart_can_link(interface_, link_);
    ++report_.bus_off_restarts;
    report();
    alarm.severity = dds::AlarmSeverity::kWarning;
    alarm.message.format("%s bus-off for %ld ms: the daemon restarted it (%s, restart %llu)", interface_.c_str(),
                         bus_off_restart_ms, how.c_str(), static_cast<unsigned long long>(report_.bus_off_restarts));
    spdlog::warn("{}", alarm.message.data);
    events_.append("can", {{"event", "bus_off_restart"},
                           {"interface", interface_},
                           {"method", how},
                           {"restarts", report_.bus_off_restarts},
                           {"ok", true}});
  } catch (const can::CanError& e) {
    alarm.severity = dds::AlarmSeverity::kCritical;
    alarm.message.format("%s bus-off for %ld ms; restart failed: %s", interface_.c_str(), bus_off_restart_ms, e.what());
    spdlog::error("{}", alarm.message.data);
    events_.append("can",
                   {{"event", "bus_off_restart"}, {"interface", interface_}, {"ok", false}, {"error", e.what()}});
  }
  if (!loop_.push_main_alarm(alarm)) spdlog::warn("alarm 0x{:04X} not raised: the loop's queue is full", alarm.code);
}

}  // namespace afsd::daemon
