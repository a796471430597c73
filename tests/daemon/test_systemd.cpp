// sd_notify messages arrive on a real NOTIFY_SOCKET, and the supervisor pets the watchdog only while
// the loop heartbeat advances.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "daemon/systemd/notifier.hpp"

namespace afsd::systemd {
namespace {

class NotifySocket : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = "/tmp/afsd-notify-" + std::to_string(::getpid()) + ".sock";
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    ASSERT_GE(fd_, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path_.copy(addr.sun_path, sizeof(addr.sun_path) - 1);
    ASSERT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
    timeval timeout{0, 200000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
  }
  void TearDown() override {
    ::unsetenv("NOTIFY_SOCKET");
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  // All datagrams that arrive within the receive timeout. The kernel queues only a few datagrams
  // (net.unix.max_dgram_qlen) before sd_notify blocks, so long tests collect in a thread.
  std::vector<std::string> drain() {
    std::vector<std::string> messages;
    char buffer[4096];
    for (;;) {
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) break;
      messages.emplace_back(buffer, static_cast<std::size_t>(n));
    }
    return messages;
  }
  void start_collecting() {
    collector_ = std::thread([this] {
      char buffer[4096];
      while (!stop_collecting_) {
        const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
        if (n > 0) collected_.emplace_back(buffer, static_cast<std::size_t>(n));
      }
    });
  }
  std::vector<std::string> stop_collecting() {
    stop_collecting_ = true;
    collector_.join();
    return collected_;
  }
  std::thread collector_;
  std::atomic<bool> stop_collecting_{false};
  std::vector<std::string> collected_;
  std::string path_;
  int fd_ = -1;
};

TEST_F(NotifySocket, ReadyCarriesStatus) {
  Notifier n;
  n.ready("loop 500 Hz, drives enabled");
  const auto messages = drain();
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_EQ(messages[0], "READY=1\nSTATUS=loop 500 Hz, drives enabled");
}

TEST_F(NotifySocket, WatchdogOnlyWhileTheHeartbeatMoves) {
  Notifier n;
  start_collecting();
  std::atomic<std::uint64_t> heartbeat{0};
  std::atomic<bool> beating{true};
  std::thread loop([&] {
    while (beating) {
      ++heartbeat;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  {
    WatchdogSupervisor supervisor(
        n, heartbeat, [] { return std::string("ok"); }, std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    beating = false;
    loop.join();
    const std::uint64_t pets_while_beating = supervisor.pets();
    EXPECT_GE(pets_while_beating, 2u);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    EXPECT_LE(supervisor.pets(), pets_while_beating + 1);  // at most the check in flight
    EXPECT_GE(supervisor.missed(), 3u);
  }
  int watchdogs = 0;
  int statuses = 0;
  for (const auto& m : stop_collecting()) {
    watchdogs += m == "WATCHDOG=1";
    statuses += m == "STATUS=ok";
  }
  EXPECT_GE(watchdogs, 2);
  EXPECT_GE(statuses, 10);
}

TEST(NotifierOutsideSystemd, IsANoOp) {
  ::unsetenv("NOTIFY_SOCKET");
  Notifier n;
  n.ready("x");
  n.watchdog();
  EXPECT_EQ(Notifier::watchdog_interval().count(), 0);
}

}  // namespace
}  // namespace afsd::systemd
