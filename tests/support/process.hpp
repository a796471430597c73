// Runs a program as a child process for tests of command-line tools: real exec, real exit code,
// stdout and stderr captured separately. A wait may have a bound below the test's CTest timeout, so
// a child that hangs fails the test with a message and the test's own clean-up (kept logs) still runs.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

extern char** environ;

namespace afsd::test {

struct ProcessResult {
  int exit_code = -1;  // -1 when killed by a signal
  std::string out;
  std::string err;  // ends with a line saying so when the bound killed it
};

// `bound`: kill the child (SIGKILL) after this long; none by default (CTest's timeout is the bound).
inline ProcessResult run_process(const std::vector<std::string>& argv,
                                 std::optional<std::chrono::seconds> bound = std::nullopt) {
  int out_pipe[2];
  int err_pipe[2];
  if (pipe(out_pipe) != 0 || pipe(err_pipe) != 0) throw std::runtime_error("pipe failed");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
  // Only the duplicates stay open in the child: a daemon it starts must not hold the pipes, or the
  // reads below would wait for the daemon to end.
  for (int fd : {out_pipe[0], err_pipe[0], out_pipe[1], err_pipe[1]}) posix_spawn_file_actions_addclose(&actions, fd);
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (rc != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    throw std::runtime_error("cannot start " + argv[0]);
  }
  ProcessResult result;
  std::array<pollfd, 2> fds{{{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}}};
  std::array<std::string*, 2> sinks{&result.out, &result.err};
  int open_fds = 2;
  const auto deadline = std::chrono::steady_clock::now() + bound.value_or(std::chrono::seconds(0));
  bool killed = false;
  while (open_fds > 0) {
    int timeout_ms = -1;
    if (bound && !killed) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        kill(pid, SIGKILL);  // its pipes close with it (no grandchild holds them: closed off above)
        killed = true;
      } else {
        timeout_ms = static_cast<int>(left.count());
      }
    }
    if (poll(fds.data(), fds.size(), timeout_ms) < 0) break;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP)) == 0) continue;
      char buffer[4096];
      const ssize_t n = read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (killed) result.err += "\n[test support: " + argv[0] + " killed after " + std::to_string(bound->count()) + " s]\n";
  return result;
}

}  // namespace afsd::test

namespace afsd::test {

// A child process running beside the test, its stdout and stderr going to files.
class BackgroundProcess {
 public:
  BackgroundProcess(const std::vector<std::string>& argv, const std::string& stdout_path,
                    const std::string& stderr_path, const std::vector<std::string>& extra_env = {}) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    args.reserve(argv.size() + 1);
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    std::vector<std::string> env_text;
    for (char** e = environ; *e != nullptr; ++e) env_text.emplace_back(*e);
    for (const auto& e : extra_env) env_text.push_back(e);
    std::vector<char*> env;
    env.reserve(env_text.size() + 1);
    for (auto& e : env_text) env.push_back(e.data());
    env.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), env.data());
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
  }
  ~BackgroundProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      wait_for_exit();
    }
  }
  BackgroundProcess(const BackgroundProcess&) = delete;
  BackgroundProcess& operator=(const BackgroundProcess&) = delete;

  void signal(int sig) const {
    if (pid_ > 0) kill(pid_, sig);
  }
  // Waits for the exit; the exit code, or -1 when a signal ended it. With a bound, past it the
  // process is killed (SIGKILL), timed_out() says so, and -1 is returned.
  int wait(std::optional<std::chrono::seconds> bound = std::nullopt) {
    if (pid_ <= 0) return exit_code_;
    if (!bound) return wait_for_exit();
    // waitpid has no timeout; a pidfd becomes readable when the process ends (Linux 5.3).
    const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid_, 0));
    if (pidfd >= 0) {
      pollfd exited{pidfd, POLLIN, 0};
      const int ready = poll(&exited, 1, static_cast<int>(std::chrono::milliseconds(*bound).count()));
      close(pidfd);
      if (ready == 0) {
        kill(pid_, SIGKILL);
        timed_out_ = true;
      }
    }
    return wait_for_exit();
  }
  bool timed_out() const { return timed_out_; }
  pid_t pid() const { return pid_; }
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      return false;
    }
    return true;
  }

 private:
  int wait_for_exit() {
    if (pid_ <= 0) return exit_code_;
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return exit_code_;
  }

  pid_t pid_ = -1;
  int exit_code_ = -1;
  bool timed_out_ = false;
};

}  // namespace afsd::test
