#include "daemon/systemd/notifier.hpp"

#include <pthread.h>
#include <systemd/sd-daemon.h>

namespace afsd::systemd {

void Notifier::ready(const std::string& status) { sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str()); }

void Notifier::status(const std::string& status) { sd_notifyf(0, "STATUS=%s", status.c_str()); }

void Notifier::watchdog() { sd_notify(0, "WATCHDOG=1"); }

void Notifier::reloading() { sd_notify(0, "RELOADING=1"); }

void Notifier::stopping() { sd_notify(0, "STOPPING=1"); }

std::chrono::microseconds Notifier::watchdog_interval() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) return std::chrono::microseconds(usec);
  return std::chrono::microseconds(0);
}

WatchdogSupervisor::WatchdogSupervisor(Notifier& notifier, const std::atomic<std::uint64_t>& loop_heartbeat,
                                       std::function<std::string()> status_line, std::chrono::microseconds check_period)
    : notifier_(notifier),
      loop_heartbeat_(loop_heartbeat),
      status_line_(std::move(status_line)),
      check_period_(check_period),
      thread_([this] { run(); }) {}

WatchdogSupervisor::~WatchdogSupervisor() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void WatchdogSupervisor::run() {
  pthread_setname_np(pthread_self(), "afsd-watchdog");  // for top -H and /proc/PID/task
  std::uint64_t last = loop_heartbeat_.load();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, check_period_, [this] { return stop_; })) {
    const std::uint64_t now = loop_heartbeat_.load();
    if (now != last) {
      notifier_.watchdog();
      ++pets_;
    } else {
      ++missed_;
    }
    last = now;
    notifier_.status(status_line_());
  }
}

}  // namespace afsd::systemd
