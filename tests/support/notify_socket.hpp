// A systemd notification socket of the test's own: an AF_UNIX datagram socket that a daemon started
// with NOTIFY_SOCKET=address() sends its sd_notify messages to (READY=1, STATUS=, WATCHDOG=1,
// STOPPING=1), as systemd would receive them. A thread drains it from the start, since sd_notify
// blocks once the kernel's queue of a few datagrams (net.unix.max_dgram_qlen) is full.
//
// The address is in the abstract namespace ("@afsd-notify-PID-N"): no file, so no limit from the
// 108 bytes of a socket path under a long test directory and no dependence on the file system
// (User-Mode Linux's hostfs); it vanishes with the socket. libsystemd's sd_notify accepts it.
#pragma once

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace afsd::test {

class NotifySocket {
 public:
  NotifySocket() {
    static std::atomic<int> sockets{0};
    name_ = "afsd-notify-" + std::to_string(::getpid()) + "-" + std::to_string(sockets++);
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("notify socket: socket() failed");
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    name_.copy(addr.sun_path + 1, sizeof(addr.sun_path) - 2);  // sun_path[0] = 0: abstract
    const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name_.size());
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), length) != 0) {
      ::close(fd_);
      throw std::runtime_error("notify socket: cannot bind @" + name_);
    }
    // The receive timeout is how often the drain thread looks at stop_.
    timeval timeout{0, 100000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    drain_ = std::thread([this] { drain(); });
  }
  ~NotifySocket() {
    stop_ = true;
    drain_.join();
    ::close(fd_);
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  // The value for NOTIFY_SOCKET.
  std::string address() const { return "@" + name_; }

  // Every message received so far, in order.
  std::vector<std::string> messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }

  // Waits until a message from index `from` of messages() on for which `wanted` holds has arrived,
  // up to `timeout_s` or until `still_waiting` returns false (the sender has exited: then what it
  // sent before, still queued in the socket, is read first); that message, or "" when none came.
  std::string wait_for(std::size_t from, const std::function<bool(const std::string&)>& wanted, double timeout_s,
                       const std::function<bool()>& still_waiting) const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    std::unique_lock<std::mutex> lock(mutex_);
    for (std::size_t seen = from;;) {
      for (; seen < messages_.size(); ++seen) {
        if (wanted(messages_[seen])) return messages_[seen];
      }
      if (std::chrono::steady_clock::now() >= until) return "";
      lock.unlock();
      const bool waiting = still_waiting();
      lock.lock();
      if (!waiting) {
        // The socket is empty once the drain thread's receive has timed out after this point.
        const std::uint64_t polls = empty_polls_;
        arrived_.wait(lock, [&] { return empty_polls_ > polls + 1; });
        for (; seen < messages_.size(); ++seen) {
          if (wanted(messages_[seen])) return messages_[seen];
        }
        return "";
      }
      arrived_.wait_for(lock, std::chrono::milliseconds(100));
    }
  }

  // The STATUS= line of a message ("READY=1\nSTATUS=loop 500 Hz" -> "loop 500 Hz"); "" when none.
  static std::string status_of(const std::string& message) {
    const auto at = message.rfind("STATUS=", 0) == 0 ? 0 : message.find("\nSTATUS=");
    if (at == std::string::npos) return "";
    const auto begin = message.find('=', at) + 1;
    return message.substr(begin, message.find('\n', begin) - begin);
  }

 private:
  void drain() {
    char buffer[4096];
    while (!stop_) {
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (n > 0) {
          messages_.emplace_back(buffer, static_cast<std::size_t>(n));
        } else {
          ++empty_polls_;
        }
      }
      arrived_.notify_all();
    }
  }

  std::string name_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  mutable std::condition_variable arrived_;
  std::vector<std::string> messages_;  // guarded by mutex_
  std::uint64_t empty_polls_ = 0;      // receives that timed out on an empty socket; guarded by mutex_
  std::thread drain_;
};

}  // namespace afsd::test
