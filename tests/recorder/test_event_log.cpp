// The event log with real files: every kind of event as a JSON line in time order, durable before
// the writer closes, rotated by size, a full queue reported rather than lost silently, and the
// previous run's end read back.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "daemon/recorder/event_log.hpp"
#include "daemon/recorder/time_text.hpp"

namespace {

namespace fs = std::filesystem;
using afsd::recorder::EventLog;
using afsd::recorder::EventLogSettings;
using afsd::recorder::LoopEvent;
using nlohmann::json;

class EventLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afsd-events-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    settings_.state_dir = dir_;
    settings_.fsync_interval_ms = 10;
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::vector<json> lines_of(const fs::path& p) {
    std::vector<json> out;
    std::ifstream in(p);
    for (std::string line; std::getline(in, line);) out.push_back(json::parse(line));
    return out;
  }

  static LoopEvent command_event(std::uint64_t id, bool accepted) {
    afsd::recorder::CommandEvent c;
    c.command.command_id = id;
    c.command.sender.set("afsd-cmd@host:1");
    c.command.sender_guid.set("01.0f.aa.bb|0.0.1.3");
    c.command.kind = afsd::dds::CommandKind::kSet;
    c.command.target_mode = afsd::dds::TargetMode::kOmega;
    c.command.omega_target_rpm = accepted ? 50.0 : 5000.0;
    c.accepted = accepted;
    if (!accepted) {
      c.field.set("omega_target_rpm");
      c.reason.set("5000 rpm is out of range; allowed 0 <= value <= 120 rpm");
    }
    return {afsd::recorder::realtime_ns(), c};
  }

  fs::path dir_;
  EventLogSettings settings_;
};

TEST_F(EventLogTest, EveryKindIsOneJsonLineInTimeOrder) {
  {
    EventLog log(settings_);
    const std::int64_t t0 = afsd::recorder::realtime_ns();
    afsd::recorder::AlarmEvent alarm;
    alarm.alarm.alarm_id = 3;
    alarm.alarm.severity = afsd::dds::AlarmSeverity::kError;
    alarm.alarm.code = 0xA001;
    alarm.alarm.source.set("screw");
    alarm.alarm.message.set("jam detected (torque \"above\" limit)");  // quotes survive as JSON
    ASSERT_TRUE(log.push({t0 + 2, alarm}));
    afsd::recorder::LifecycleEvent lifecycle;
    lifecycle.from = "running";
    lifecycle.to = "safe_stop";
    lifecycle.reason.set("lost heartbeat of the screw drive");
    ASSERT_TRUE(log.push({t0 + 1, lifecycle}));
    afsd::recorder::CalibrationEvent calibration;
    calibration.version = 2;
    calibration.powder_name.set("A");
    calibration.phi_gap = 0.41;
    ASSERT_TRUE(log.push({t0 + 3, calibration}));
    LoopEvent rejected = command_event(11, false);
    rejected.time_unix_ns = t0 + 4;
    ASSERT_TRUE(log.push(rejected));
    log.append("daemon", {{"event", "stopped"}});
  }
  const auto events = lines_of(dir_ / "events.jsonl");
  ASSERT_EQ(events.size(), 5u);
  EXPECT_EQ(events[0]["kind"], "lifecycle");
  EXPECT_EQ(events[0]["reason"], "lost heartbeat of the screw drive");
  EXPECT_EQ(events[1]["kind"], "alarm");
  EXPECT_EQ(events[1]["code"], 0xA001);
  EXPECT_EQ(events[1]["severity"], "error");
  EXPECT_EQ(events[1]["message"], "jam detected (torque \"above\" limit)");
  EXPECT_EQ(events[2]["kind"], "calibration");
  EXPECT_EQ(events[2]["phi_gap"], 0.41);
  EXPECT_EQ(events[3]["kind"], "command");
  EXPECT_EQ(events[3]["accepted"], false);
  EXPECT_EQ(events[3]["sender"], "afsd-cmd@host:1");
  EXPECT_EQ(events[3]["sender_guid"], "01.0f.aa.bb|0.0.1.3");
  EXPECT_EQ(events[3]["field"], "omega_target_rpm");
  EXPECT_EQ(events[3]["omega_target_rpm"], 5000.0);
  EXPECT_EQ(events[4]["kind"], "daemon");
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i]["seq"], i + 1);
    EXPECT_EQ(afsd::recorder::parse_since(events[i]["time"], 0).value() / 1000,
              events[i]["time_unix_ns"].get<std::int64_t>() / 1000);
  }
}

// Written and fsync'ed by the writer on its own, while the log stays open: nothing waits for a close.
TEST_F(EventLogTest, EventsReachTheFileWhileTheLogIsOpen) {
  EventLog log(settings_);
  for (std::uint64_t i = 0; i < 20; ++i) ASSERT_TRUE(log.push(command_event(i, i % 2 == 0)));
  for (int i = 0; i < 2000 && log.events_synced() < 20; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(log.events_synced(), 20u);
  EXPECT_EQ(lines_of(log.path()).size(), 20u);
}

TEST_F(EventLogTest, RotatesBySizeAndKeepsTheConfiguredNumberOfFiles) {
  settings_.rotate_bytes = 1000;
  settings_.rotated_files = 2;
  {
    EventLog log(settings_);
    for (std::uint64_t i = 0; i < 60; ++i) {
      log.append("test", {{"i", i}, {"padding", std::string(80, 'x')}});
      if (i % 5 == 4) {  // several batches, so several rotations
        for (int k = 0; k < 2000 && log.events_synced() < i + 1; ++k) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
      }
    }
  }
  const auto files = afsd::recorder::event_log_files(dir_);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].filename(), "events.2.jsonl");
  EXPECT_EQ(files[1].filename(), "events.1.jsonl");
  EXPECT_EQ(files[2].filename(), "events.jsonl");
  EXPECT_FALSE(fs::exists(dir_ / "events.3.jsonl"));
  const auto events = afsd::recorder::read_events(dir_, 0);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back()["i"], 59);
  for (std::size_t k = 1; k < events.size(); ++k) EXPECT_EQ(events[k]["seq"], events[k - 1]["seq"].get<int>() + 1);
  EXPECT_LT(events.size(), 60u);  // the oldest were rotated away
}

TEST_F(EventLogTest, AFullQueueIsCountedAndTheLossLogged) {
  settings_.fsync_interval_ms = 10000;  // nothing drained until the log closes
  {
    EventLog log(settings_);
    std::size_t refused = 0;
    for (std::uint64_t i = 0; i < EventLog::kQueueCapacity + 44; ++i)
      refused += log.push(command_event(i, true)) ? 0 : 1;
    EXPECT_EQ(refused, 44u);
    EXPECT_EQ(log.events_dropped(), 44u);
  }
  const auto events = lines_of(dir_ / "events.jsonl");
  ASSERT_EQ(events.size(), EventLog::kQueueCapacity + 1);
  bool reported = false;
  for (const auto& e : events) reported |= e["kind"] == "event_log" && e["dropped_events"] == 44;
  EXPECT_TRUE(reported);
}

TEST_F(EventLogTest, ReadsWhetherThePreviousRunEndedCleanly) {
  EXPECT_FALSE(afsd::recorder::read_previous_run(dir_, 3).found);
  {
    EventLog log(settings_);
    log.append("daemon", {{"event", "started"}});
    log.push(command_event(1, true));
    log.append("daemon", {{"event", "stopped"}});
  }
  auto previous = afsd::recorder::read_previous_run(dir_, 2);
  ASSERT_TRUE(previous.found);
  EXPECT_TRUE(previous.clean);
  ASSERT_EQ(previous.last_events.size(), 2u);
  EXPECT_EQ(previous.last_events[1]["event"], "stopped");
  {
    EventLog log(settings_);  // appends to the same file: the next run, killed after a command
    log.append("daemon", {{"event", "started"}});
    log.push(command_event(2, false));
  }
  // A torn line (power lost in the middle of a write) is skipped.
  std::ofstream(dir_ / "events.jsonl", std::ios::app) << "{\"kind\":\"alar";
  previous = afsd::recorder::read_previous_run(dir_, 5);
  ASSERT_TRUE(previous.found);
  EXPECT_FALSE(previous.clean);
  EXPECT_EQ(previous.last_events.back()["kind"], "command");
  EXPECT_EQ(previous.last_events.back()["command_id"], 2);
  std::size_t skipped = 0;
  EXPECT_EQ(afsd::recorder::read_events(dir_, 0, &skipped).size(), 5u);
  EXPECT_EQ(skipped, 1u);
}

TEST_F(EventLogTest, ReadEventsFromATime) {
  {
    EventLog log(settings_);
    log.append("test", {{"i", 1}});
  }
  const std::int64_t between = afsd::recorder::realtime_ns();
  {
    EventLog log(settings_);
    log.append("test", {{"i", 2}});
  }
  const auto events = afsd::recorder::read_events(dir_, between);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]["i"], 2);
}

}  // namespace
