// The flight recorder and the event log with afsd-feederd as a process on simulated drives, steered
// with afsd-cmd over real DDS: a forced jam is recorded and afsd-replay finds it in the trace,
// `afsd-cmd dump` writes a recording, the event log keeps every acknowledged command across a
// SIGKILL, and the next start says whether the previous run ended cleanly.
#include <gtest/gtest.h>

#include "daemon/alarm_codes.hpp"
#include "daemon/recorder/event_log.hpp"
#include "tests/support/daemon_fixture.hpp"

namespace afsd::test {
namespace {

namespace alarm_code = afsd::daemon::alarm_code;

// Polls `done` until it holds or `timeout_s` passes: waits for a state, not for a time.
bool eventually(const std::function<bool()>& done, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    sleep_s(0.1);
  }
  return done();
}

class Recorder : public Daemon {
 protected:
  // The recording whose name ends in -<cause> (or has it among several causes), if there is one.
  std::optional<fs::path> recording_with(const std::string& cause) const {
    const fs::path dir = state_dir() / "recordings";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (!name.starts_with(".") && name.find(cause) != std::string::npos) return e.path();
    }
    return std::nullopt;
  }
  std::vector<json> events() const { return afsd::recorder::read_events(state_dir(), 0); }
  std::size_t count(const std::vector<json>& events, const std::function<bool(const json&)>& match) const {
    return static_cast<std::size_t>(std::count_if(events.begin(), events.end(), match));
  }
};

TEST_F(Recorder, ForcedJamIsRecordedAndAfsdReplayFindsItInTheTrace) {
  start();
  ok({"gap", "--gap-mm", "6"});  // wider than the rig's 3 mm: the speed it allows jams the real gap
  ok({"enable"});
  ok({"set", "--omega-rpm", "100", "--u-mm-s", "10"});
  std::optional<fs::path> recording;
  ASSERT_TRUE(eventually([&] { return (recording = recording_with("jam")).has_value(); }, 60.0))
      << "no jam recording in " << state_dir();

  const json header = json::parse(read_text(*recording / "header.json"));
  EXPECT_NE(header["causes"].dump().find("jam"), std::string::npos) << header.dump();
  EXPECT_EQ(header["config_hash"].get<std::string>().substr(0, 8), "fnv1a64:");
  EXPECT_GT(header["frames"].get<int>(), 100);
  const std::string csv = read_text(*recording / "samples.csv");
  EXPECT_NE(csv.find(",running,1,"), std::string::npos) << "no sample of the loop feeding";

  const auto replay =
      run_process({kBin + "/afsd-replay", "--json", "--config", config(), (*recording / "frames.log").string()});
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  std::vector<json> replayed;
  std::istringstream lines(replay.out);
  for (std::string line; std::getline(lines, line);) replayed.push_back(json::parse(line));
  ASSERT_FALSE(replayed.empty());
  EXPECT_EQ(replayed.back()["event"], "summary");
  EXPECT_EQ(replayed.back()["frames"], header["frames"]);
  bool jam = false;
  bool enabled = false;
  for (const auto& e : replayed) {
    jam |= e["event"] == "jam_detected" && e["source"] == "screw";
    enabled |= e["event"] == "state" && e["source"] == "screw" && e["to"] == "operation enabled";
  }
  EXPECT_TRUE(jam) << replay.out;
  EXPECT_TRUE(enabled) << replay.out;
  // The text form names the same jam.
  const auto text = run_process({kBin + "/afsd-replay", "--config", config(), (*recording / "frames.log").string()});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("jam_detected"), std::string::npos) << text.out;

  // The event log has the jam alarm and the recording.
  ASSERT_TRUE(eventually(
      [&] {
        const auto e = events();
        return count(e, [](const json& j) { return j["kind"] == "alarm" && j["code"] == alarm_code::kJamDetected; }) >
                   0 &&
               count(e, [](const json& j) { return j["kind"] == "recording"; }) > 0;
      },
      10.0));
}

TEST_F(Recorder, DumpCommandWritesARecordingAndTheEventLogNamesItsSender) {
  start();
  ok({"dump"});
  std::optional<fs::path> recording;
  ASSERT_TRUE(eventually([&] { return (recording = recording_with("operator")).has_value(); }, 30.0));
  for (const char* file : {"frames.log", "samples.csv", "header.json"})
    EXPECT_TRUE(fs::exists(*recording / file)) << file;
  // can-utils reads the trace.
  const auto asc = run_process({"/usr/bin/log2asc", "-I", (*recording / "frames.log").string(), "sim"});
  ASSERT_EQ(asc.exit_code, 0) << asc.err;
  EXPECT_NE(asc.out.find(" Rx "), std::string::npos);
  EXPECT_NE(asc.out.find(" Tx "), std::string::npos);

  json dump;
  ASSERT_TRUE(eventually(
      [&] {
        for (const auto& e : events()) {
          if (e["kind"] == "command" && e["command"] == "dump") dump = e;
        }
        return !dump.is_null();
      },
      10.0));
  EXPECT_EQ(dump["accepted"], true);
  EXPECT_TRUE(dump["sender"].get<std::string>().starts_with("afsd-cmd@")) << dump.dump();
  EXPECT_FALSE(dump["sender_guid"].get<std::string>().empty()) << dump.dump();

  const auto shown = run_process({kBin + "/afsd-monitor", "--config", config(), "--events", "--since", "1h"});
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_NE(shown.out.find("command dump from 'afsd-cmd@"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("lifecycle enabling -> running"), std::string::npos) << shown.out;
  const auto later = run_process({kBin + "/afsd-monitor", "--config", config(), "--events", "--since", "@4000000000"});
  ASSERT_EQ(later.exit_code, 0) << later.err;
  EXPECT_EQ(later.out, "");
  const auto bad = run_process({kBin + "/afsd-monitor", "--config", config(), "--events", "--since", "yesterday"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--since 'yesterday'"), std::string::npos) << bad.err;
}

// A drive trip (the traverse's AL001, EMCY 0x2310) is a fault and a safe stop, each a recording; a
// SIGTERM after that alarm records again, and that recording reaches back to the safe stop.
TEST_F(Recorder, ADriveFaultIsRecordedWithItsSafeStopAndSigtermAfterTheAlarmRecordsAgain) {
  feed_then_trip_the_traverse();
  std::optional<fs::path> fault, safe_stop;
  ASSERT_TRUE(eventually(
      [&] {
        fault = recording_with("fault");
        safe_stop = recording_with("safe_stop");
        return fault && safe_stop;
      },
      60.0))
      << "no fault and safe_stop recordings in " << state_dir();
  EXPECT_FALSE(recording_with("sigterm_after_alarm")) << "recorded a SIGTERM that has not come";
  for (const auto& recording : {*fault, *safe_stop}) {
    const json header = json::parse(read_text(recording / "header.json"));
    EXPECT_GT(header["frames"].get<int>(), 0) << recording;
  }

  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait(), 0);
  const auto after_alarm = recording_with("sigterm_after_alarm");
  ASSERT_TRUE(after_alarm) << "SIGTERM after an alarm wrote no recording in " << state_dir();
  const json header = json::parse(read_text(*after_alarm / "header.json"));
  EXPECT_NE(header["causes"].dump().find("sigterm_after_alarm"), std::string::npos) << header.dump();
  EXPECT_NE(read_text(*after_alarm / "samples.csv").find(",safe_stop,"), std::string::npos)
      << "the SIGTERM recording does not reach back to the safe stop";
  daemon_.reset();
}

// Every command the daemon acknowledged is in the log after a SIGKILL, but for one the last fsync
// interval (recorder.event_fsync_interval_ms) may still have held; counted, not timed.
TEST_F(Recorder, EventLogSurvivesSigkillAndTheRestartReportsTheEnd) {
  start();
  constexpr int kCommands = 6;
  int rejected = 0;
  for (int i = 0; i < kCommands; ++i) {
    const auto r = i % 2 == 0 ? cmd({"disable"}) : cmd({"set", "--omega-rpm", "5000"});
    ASSERT_EQ(r.exit_code, i % 2 == 0 ? 0 : 1) << r.err;  // answered: accepted, or rejected with a reason
    rejected += r.exit_code == 1;
  }
  daemon_->signal(SIGKILL);
  daemon_->wait();
  const auto after_kill = events();
  const std::size_t logged = count(after_kill, [](const json& e) { return e["kind"] == "command"; });
  std::cout << logged << " of " << kCommands << " acknowledged commands in the event log after SIGKILL\n";
  EXPECT_GE(logged, static_cast<std::size_t>(kCommands - 1));
  EXPECT_LE(logged, static_cast<std::size_t>(kCommands));
  for (const auto& e : after_kill) {
    if (e["kind"] == "command" && e["accepted"] == false) {
      EXPECT_EQ(e["field"], "omega_target_rpm");
      EXPECT_NE(e["reason"].get<std::string>().find("out of range"), std::string::npos) << e.dump();
    }
  }
  EXPECT_GE(count(after_kill,
                  [](const json& e) { return e["kind"] == "alarm" && e["code"] == alarm_code::kCommandRejected; }),
            static_cast<std::size_t>(rejected - 1));
  EXPECT_EQ(count(after_kill, [](const json& e) { return e["kind"] == "daemon" && e["event"] == "stopped"; }), 0u);

  start_daemon();  // after the kill
  EXPECT_NE(read_text(dir_ / "daemon.err").find("the previous run did NOT end cleanly"), std::string::npos)
      << read_text(dir_ / "daemon.err");
  ASSERT_TRUE(eventually(
      [&] {
        const auto e = events();
        return count(e, [](const json& j) {
                 return j["kind"] == "alarm" && j["code"] == alarm_code::kPreviousRunUnclean;
               }) == 1;
      },
      10.0));
  const auto restarted = events();
  const json started = *std::find_if(restarted.rbegin(), restarted.rend(),
                                     [](const json& e) { return e["kind"] == "daemon" && e["event"] == "started"; });
  EXPECT_EQ(started["previous_run_clean"], false);

  daemon_->signal(SIGTERM);
  ASSERT_EQ(daemon_->wait(), 0);
  const auto stopped = events();
  EXPECT_EQ(stopped.back()["kind"], "daemon");
  EXPECT_EQ(stopped.back()["event"], "stopped");
  start_daemon();
  EXPECT_NE(read_text(dir_ / "daemon.err").find("the previous run ended cleanly"), std::string::npos)
      << read_text(dir_ / "daemon.err");
  ASSERT_TRUE(eventually(
      [&] {
        const auto e = events();
        return count(e, [](const json& j) {
                 return j["kind"] == "alarm" && j["code"] == alarm_code::kPreviousRunClean;
               }) == 1;
      },
      10.0));
}

}  // namespace
}  // namespace afsd::test
