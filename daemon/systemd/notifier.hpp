// systemd integration (docs/architecture.md section 8): READY=1 once the drives are enabled and the loop runs,
// WATCHDOG=1 only while the loop's heartbeat advances (a supervisor thread checks it; no blind
// timer), STATUS= with a one-line health summary, STOPPING=1 and RELOADING=1 around SIGTERM/SIGHUP.
// Outside systemd (no NOTIFY_SOCKET) every call is a no-op.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace afsd::systemd {

class Notifier {
 public:
  void ready(const std::string& status);
  void status(const std::string& status);
  void watchdog();
  void reloading();
  void stopping();

  // The WatchdogSec= interval systemd asked for, zero when none.
  static std::chrono::microseconds watchdog_interval();
};

// Pets the watchdog from a thread of its own, at half the watchdog interval, and only when the
// loop's heartbeat counter has moved since the last check: a stuck loop stops the pets and systemd
// restarts the service. Also refreshes STATUS= from `status_line` once per check.
class WatchdogSupervisor {
 public:
  WatchdogSupervisor(Notifier& notifier, const std::atomic<std::uint64_t>& loop_heartbeat,
                     std::function<std::string()> status_line, std::chrono::microseconds check_period);
  ~WatchdogSupervisor();
  WatchdogSupervisor(const WatchdogSupervisor&) = delete;
  WatchdogSupervisor& operator=(const WatchdogSupervisor&) = delete;

  std::uint64_t pets() const { return pets_.load(); }
  std::uint64_t missed() const { return missed_.load(); }

 private:
  void run();

  Notifier& notifier_;
  const std::atomic<std::uint64_t>& loop_heartbeat_;
  std::function<std::string()> status_line_;
  std::chrono::microseconds check_period_;
  std::atomic<std::uint64_t> pets_{0};
  std::atomic<std::uint64_t> missed_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace afsd::systemd
