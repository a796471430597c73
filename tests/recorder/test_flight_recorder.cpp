// The flight recorder with real files: what a recording holds and in which format (candump log that
// log2asc reads, CSV, JSON header), that it appears whole, and that recordings are bounded.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "daemon/recorder/flight_recorder.hpp"
#include "tests/support/process.hpp"
#include "tools/replay/candump_log.hpp"

namespace {

namespace fs = std::filesystem;
using afsd::recorder::DumpCause;
using afsd::recorder::FlightRecorder;
using afsd::recorder::FlightRecorderSettings;

class FlightRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afsd-recorder-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    settings_.state_dir = dir_;
    settings_.window_s = 30.0;
    settings_.loop_rate_hz = 100.0;
    settings_.sync_rate_hz = 100.0;
    settings_.interface = "vcan0";
    settings_.header = {{"config_hash", "fnv1a64:0123"}, {"screw_node_id", 1}};
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Waits (for the writer, not for a time) until `count` recordings are written.
  static void wait_written(const FlightRecorder& r, std::uint64_t count) {
    for (int i = 0; i < 2000 && r.recordings_written() < count; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_GE(r.recordings_written(), count);
  }

  std::vector<fs::path> recordings() const {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir_ / "recordings")) out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
  }

  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  static afsd::can::Frame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
    afsd::can::Frame f;
    f.id = id;
    for (std::uint8_t b : bytes) f.data[f.len++] = b;
    return f;
  }

  fs::path dir_;
  FlightRecorderSettings settings_;
};

TEST_F(FlightRecorderTest, RecordingHoldsFramesInCandumpFormatSamplesAsCsvAndAHeader) {
  FlightRecorder recorder(settings_);
  using afsd::canopen::FrameDirection;
  recorder.on_frame(frame(0x181, {0x37, 0x02, 0xE8, 0x03, 0x00, 0x00}), FrameDirection::kReceived);
  recorder.on_frame(frame(0x080, {}), FrameDirection::kSent);
  afsd::can::Frame extended = frame(0x1ABCDEF0, {0xDE, 0xAD});
  extended.extended = true;
  recorder.on_frame(extended, FrameDirection::kReceived);
  afsd::can::Frame remote = frame(0x701, {});
  remote.rtr = true;
  recorder.on_frame(remote, FrameDirection::kSent);
  afsd::recorder::LoopSampleRecord s;
  s.time_unix_ns = 1797446553000000000;
  s.cycle = 7;
  s.lifecycle = "running";
  s.omega_cmd_rpm = 42.5;
  s.clamp_reason = "jam_margin";
  s.jam_phase = "monitoring";
  s.screw_state = "operation enabled";
  s.traverse_state = "operation enabled";
  recorder.record(s);
  recorder.request_dump(DumpCause::kOperator);
  wait_written(recorder, 1);

  const auto dirs = recordings();
  ASSERT_EQ(dirs.size(), 1u);
  EXPECT_TRUE(dirs[0].filename().string().ends_with("-operator")) << dirs[0];

  const std::string frames = read(dirs[0] / "frames.log");
  std::istringstream lines(frames);
  std::vector<std::string> got;
  for (std::string line; std::getline(lines, line);) got.push_back(line.substr(line.find(')') + 1));
  ASSERT_EQ(got.size(), 4u) << frames;
  EXPECT_EQ(got[0], " vcan0 181#3702E8030000 R");
  EXPECT_EQ(got[1], " vcan0 080# T");
  EXPECT_EQ(got[2], " vcan0 1ABCDEF0#DEAD R");
  EXPECT_EQ(got[3], " vcan0 701#R T");
  // afsd-replay's reader takes back what was written.
  std::istringstream again(frames);
  const auto parsed = afsd::replay::read_candump_log(again, "frames.log");
  ASSERT_EQ(parsed.size(), 4u);
  EXPECT_EQ(parsed[0].frame.id, 0x181u);
  EXPECT_EQ(parsed[0].frame.len, 6);
  EXPECT_EQ(parsed[0].direction, 'R');
  EXPECT_TRUE(parsed[2].frame.extended);
  EXPECT_TRUE(parsed[3].frame.rtr);
  EXPECT_LE(parsed[0].time_unix_ns, parsed[3].time_unix_ns);

  // can-utils' log2asc reads it: Rx and Tx as the daemon saw them.
  const auto asc = afsd::test::run_process({"/usr/bin/log2asc", "-I", (dirs[0] / "frames.log").string(), "vcan0"});
  ASSERT_EQ(asc.exit_code, 0) << asc.err;
  EXPECT_NE(asc.out.find("181             Rx   d 6 37 02 E8 03 00 00"), std::string::npos) << asc.out;
  EXPECT_NE(asc.out.find("80              Tx   d 0"), std::string::npos) << asc.out;

  const std::string csv = read(dirs[0] / "samples.csv");
  EXPECT_TRUE(csv.starts_with("time_unix_ns,cycle,lifecycle,enabled,omega_asked_rpm,omega_cmd_rpm")) << csv;
  EXPECT_NE(csv.find("\n1797446553000000000,7,running,0,0,42.5,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",jam_margin,monitoring,operation enabled,operation enabled,"), std::string::npos) << csv;

  const auto header = nlohmann::json::parse(read(dirs[0] / "header.json"));
  EXPECT_EQ(header["causes"], nlohmann::json::array({"operator"}));
  EXPECT_EQ(header["config_hash"], "fnv1a64:0123");
  EXPECT_EQ(header["frames"], 4);
  EXPECT_EQ(header["samples"], 1);
  EXPECT_EQ(header["interface"], "vcan0");
  EXPECT_TRUE(header.contains("time"));
}

TEST_F(FlightRecorderTest, ReceivedFramesKeepTheirReceptionTimeAndSentOnesTheirCycles) {
  FlightRecorder recorder(settings_);
  using afsd::canopen::FrameDirection;
  // Before any cycle: the clock, read when the frame is taken.
  const auto before_ns = std::chrono::system_clock::now().time_since_epoch().count();
  recorder.on_frame(frame(0x000, {0x82, 0x01}), FrameDirection::kSent);
  const auto after_ns = std::chrono::system_clock::now().time_since_epoch().count();
  constexpr std::int64_t kCycleNs = 1797446553'250000000;
  constexpr std::int64_t kReceivedNs = 1797446553'248123000;
  recorder.begin_cycle(kCycleNs);
  afsd::can::Frame received = frame(0x181, {0x37, 0x02});
  received.timestamp = std::chrono::nanoseconds(kReceivedNs);
  recorder.on_frame(received, FrameDirection::kReceived);
  recorder.on_frame(frame(0x201, {0x0F, 0x00}), FrameDirection::kSent);
  recorder.on_frame(frame(0x080, {}), FrameDirection::kSent);
  recorder.request_dump(DumpCause::kOperator);
  wait_written(recorder, 1);
  std::istringstream in(read(recordings().at(0) / "frames.log"));
  const auto frames = afsd::replay::read_candump_log(in, "frames.log");
  ASSERT_EQ(frames.size(), 4u);
  // candump's log keeps microseconds.
  EXPECT_GE(frames[0].time_unix_ns, before_ns / 1000 * 1000);
  EXPECT_LE(frames[0].time_unix_ns, after_ns);
  EXPECT_EQ(frames[1].time_unix_ns, kReceivedNs / 1000 * 1000);
  EXPECT_EQ(frames[2].time_unix_ns, kCycleNs);
  EXPECT_EQ(frames[3].time_unix_ns, kCycleNs);
}

TEST_F(FlightRecorderTest, TheRingKeepsTheNewestFramesUpToItsCapacity) {
  settings_.window_s = 1.0;
  settings_.sync_rate_hz = 10.0;  // 1 s x (20 x 10 + 2000) + 1 = 2201 frames
  FlightRecorder recorder(settings_);
  ASSERT_EQ(afsd::recorder::frame_capacity(settings_), 2201u);
  for (std::uint32_t i = 0; i < 5000; ++i) {
    recorder.on_frame(frame(0x181, {static_cast<std::uint8_t>(i >> 8), static_cast<std::uint8_t>(i)}),
                      afsd::canopen::FrameDirection::kReceived);
  }
  recorder.request_dump(DumpCause::kJam);
  wait_written(recorder, 1);
  std::istringstream in(read(recordings().at(0) / "frames.log"));
  const auto frames = afsd::replay::read_candump_log(in, "frames.log");
  ASSERT_EQ(frames.size(), 2201u);
  EXPECT_EQ(frames.back().frame.data[0] << 8 | frames.back().frame.data[1], 4999);
  EXPECT_EQ(frames.front().frame.data[0] << 8 | frames.front().frame.data[1], 5000 - 2201);
}

TEST_F(FlightRecorderTest, RecordingsAreBoundedByCountAndTheOldestGoFirst) {
  settings_.max_recordings = 2;
  FlightRecorder recorder(settings_);
  recorder.request_dump(DumpCause::kJam);
  wait_written(recorder, 1);
  const fs::path first = recordings().at(0);
  recorder.request_dump(DumpCause::kFault);
  wait_written(recorder, 2);
  recorder.request_dump(DumpCause::kSafeStop);
  wait_written(recorder, 3);
  const auto left = recordings();
  ASSERT_EQ(left.size(), 2u);
  EXPECT_FALSE(fs::exists(first));
  EXPECT_TRUE(left[0].filename().string().ends_with("-fault")) << left[0];
  EXPECT_TRUE(left[1].filename().string().ends_with("-safe_stop")) << left[1];
}

TEST_F(FlightRecorderTest, RecordingsAreBoundedBySizeAndTheNewestStays) {
  settings_.max_total_bytes = 1;  // smaller than any recording
  FlightRecorder recorder(settings_);
  recorder.request_dump(DumpCause::kJam);
  wait_written(recorder, 1);
  recorder.request_dump(DumpCause::kOperator);
  wait_written(recorder, 2);
  const auto left = recordings();
  ASSERT_EQ(left.size(), 1u);
  EXPECT_TRUE(left[0].filename().string().ends_with("-operator")) << left[0];
}

TEST_F(FlightRecorderTest, ATemporaryLeftByACrashIsRemovedAndNeverCountsAsARecording) {
  fs::create_directories(dir_ / "recordings" / ".partial-20261216T000000.000Z-jam");
  std::ofstream(dir_ / "recordings" / ".partial-20261216T000000.000Z-jam" / "frames.log") << "(1.000000) x 080#\n";
  FlightRecorder recorder(settings_);
  EXPECT_TRUE(recordings().empty());
  recorder.request_dump(DumpCause::kSigtermAfterAlarm);
  wait_written(recorder, 1);
  const auto left = recordings();
  ASSERT_EQ(left.size(), 1u);
  EXPECT_TRUE(left[0].filename().string().ends_with("-sigterm_after_alarm")) << left[0];
  for (const char* file : {"frames.log", "samples.csv", "header.json"}) EXPECT_TRUE(fs::exists(left[0] / file)) << file;
}

TEST_F(FlightRecorderTest, ARequestStillPendingIsWrittenBeforeTheRecorderStops) {
  {
    FlightRecorder recorder(settings_);
    recorder.request_dump(DumpCause::kSigtermAfterAlarm);
  }
  ASSERT_EQ(recordings().size(), 1u);
}

}  // namespace
