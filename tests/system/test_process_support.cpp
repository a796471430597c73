// The test support's child processes (tests/support/process.hpp): a bounded wait ends a child that
// hangs, says so, and leaves no process behind; an unbounded one returns the exit code.
#include <gtest/gtest.h>

#include <chrono>

#include "tests/support/process.hpp"

namespace {

using afsd::test::BackgroundProcess;
using afsd::test::run_process;

TEST(ProcessSupport, RunProcessPastItsBoundIsKilledAndSaysSo) {
  // The 1 s is the bound under test; sleep 600 outlasts it however slow the host. (What the child
  // printed first is not asserted: a stalled host may not run it before the bound.)
  const auto r = run_process({"/bin/sleep", "600"}, std::chrono::seconds(1));
  EXPECT_EQ(r.exit_code, -1);
  EXPECT_NE(r.err.find("killed after 1 s"), std::string::npos) << r.err;
}

TEST(ProcessSupport, RunProcessWithinItsBoundKeepsTheExitCode) {
  const auto r = run_process({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"}, std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
}

TEST(ProcessSupport, BackgroundWaitPastItsBoundKillsTheProcess) {
  BackgroundProcess p({"/bin/sleep", "600"}, "/dev/null", "/dev/null");
  const pid_t pid = p.pid();
  EXPECT_EQ(p.wait(std::chrono::seconds(1)), -1);
  EXPECT_TRUE(p.timed_out());
  EXPECT_FALSE(p.running());
  EXPECT_NE(::kill(pid, 0), 0);  // reaped: the PID is gone
}

TEST(ProcessSupport, BackgroundWaitWithinItsBoundReturnsTheExitCode) {
  BackgroundProcess p({"/bin/sh", "-c", "exit 4"}, "/dev/null", "/dev/null");
  EXPECT_EQ(p.wait(std::chrono::seconds(60)), 4);
  EXPECT_FALSE(p.timed_out());
}

}  // namespace
