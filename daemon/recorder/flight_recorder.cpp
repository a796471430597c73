#include "daemon/recorder/flight_recorder.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <vector>

#include "daemon/recorder/atomic_file.hpp"
#include "daemon/recorder/time_text.hpp"

namespace afsd::recorder {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPartialPrefix = ".partial-";
// How often the writer looks for a request: the loop only sets a flag, it never wakes anyone.
constexpr std::chrono::milliseconds kPollInterval{20};

constexpr DumpCause kAllCauses[] = {DumpCause::kJam, DumpCause::kFault, DumpCause::kSafeStop,
                                    DumpCause::kSigtermAfterAlarm, DumpCause::kOperator};

std::string causes_text(std::uint32_t causes, char separator) {
  std::string out;
  for (DumpCause c : kAllCauses) {
    if ((causes & static_cast<std::uint32_t>(c)) == 0) continue;
    if (!out.empty()) out += separator;
    out += to_string(c);
  }
  return out;
}

// candump's log line: "(1436509052.249713) can0 123#DEADBEEF" (8 hex digits for an extended ID,
// "#R" for a remote frame), then R or T as candump -L -x writes it for log2asc.
void write_candump_line(std::FILE* out, const FrameRecord& f, const std::string& interface) {
  const std::int64_t s = f.time_unix_ns / 1'000'000'000;
  const std::int64_t us = (f.time_unix_ns % 1'000'000'000) / 1000;
  std::fprintf(out, "(%lld.%06lld) %s ", static_cast<long long>(s), static_cast<long long>(us), interface.c_str());
  std::fprintf(out, f.extended ? "%08X#" : "%03X#", f.id);
  if (f.rtr) {
    std::fputc('R', out);
  } else {
    for (std::uint8_t i = 0; i < f.len && i < 8; ++i) std::fprintf(out, "%02X", f.data[i]);
  }
  std::fputs(f.sent ? " T\n" : " R\n", out);
}

constexpr const char* kSampleColumns =
    "time_unix_ns,cycle,lifecycle,enabled,omega_asked_rpm,omega_cmd_rpm,omega_rpm,u_asked_mm_s,u_cmd_mm_s,u_mm_s,"
    "screw_torque_percent,traverse_torque_percent,rf,rf_crit,margin,clamp_reason,jam_phase,screw_state,"
    "traverse_state,model_version,deposited_g\n";

void write_sample_row(std::FILE* out, const LoopSampleRecord& s) {
  std::fprintf(out, "%lld,%llu,%s,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%s,%s,%s,%s,%u,%.6g\n",
               static_cast<long long>(s.time_unix_ns), static_cast<unsigned long long>(s.cycle), s.lifecycle,
               s.enabled ? 1 : 0, s.omega_asked_rpm, s.omega_cmd_rpm, s.omega_rpm, s.u_asked_mm_s, s.u_cmd_mm_s,
               s.u_mm_s, s.screw_torque_percent, s.traverse_torque_percent, s.rf, s.rf_crit, s.margin, s.clamp_reason,
               s.jam_phase, s.screw_state, s.traverse_state, s.model_version, s.deposited_g);
}

// Keeps the records of the last `window_ns` before the newest one.
template <typename Record>
void keep_window(std::vector<Record>& records, std::int64_t window_ns) {
  if (records.empty()) return;
  const std::int64_t from = records.back().time_unix_ns - window_ns;
  const auto first =
      std::find_if(records.begin(), records.end(), [from](const Record& r) { return r.time_unix_ns >= from; });
  records.erase(records.begin(), first);
}

std::uint64_t folder_bytes(const fs::path& dir) {
  std::uint64_t total = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file(ec)) total += entry.file_size(ec);
  }
  return total;
}

}  // namespace

const char* to_string(DumpCause cause) {
  switch (cause) {
    case DumpCause::kJam: return "jam";
    case DumpCause::kFault: return "fault";
    case DumpCause::kSafeStop: return "safe_stop";
    case DumpCause::kSigtermAfterAlarm: return "sigterm_after_alarm";
    case DumpCause::kOperator: return "operator";
  }
  return "unknown";
}

std::size_t frame_capacity(const FlightRecorderSettings& s) {
  return static_cast<std::size_t>(s.window_s * (20.0 * s.sync_rate_hz + 2000.0)) + 1;
}

FlightRecorder::FlightRecorder(FlightRecorderSettings settings)
    : settings_(std::move(settings)),
      dir_(settings_.state_dir / "recordings"),
      frames_(frame_capacity(settings_)),
      samples_(static_cast<std::size_t>(settings_.window_s * settings_.loop_rate_hz) + 1) {
  fs::create_directories(dir_);
  for (const auto& entry : fs::directory_iterator(dir_)) {
    if (entry.path().filename().string().starts_with(kPartialPrefix)) fs::remove_all(entry.path());
  }
  writer_ = std::thread([this] { run(); });
}

FlightRecorder::~FlightRecorder() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  writer_.join();
}

void FlightRecorder::on_frame(const can::Frame& frame, canopen::FrameDirection direction) noexcept {
  FrameRecord r;
  if (frame.timestamp.count() != 0) {
    r.time_unix_ns = frame.timestamp.count();
  } else {
    r.time_unix_ns = cycle_unix_ns_ != 0 ? cycle_unix_ns_ : realtime_ns();
  }
  r.id = frame.id;
  r.len = frame.len;
  r.extended = frame.extended;
  r.rtr = frame.rtr;
  r.sent = direction == canopen::FrameDirection::kSent;
  r.data = frame.data;
  frames_.push(r);
}

void FlightRecorder::request_dump(DumpCause cause) noexcept {
  pending_.fetch_or(static_cast<std::uint32_t>(cause), std::memory_order_release);
}

void FlightRecorder::flush() const {
  while (pending_.load(std::memory_order_seq_cst) != 0 || busy_.load(std::memory_order_seq_cst)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void FlightRecorder::run() {
  pthread_setname_np(pthread_self(), "afsd-recorder");  // for top -H and /proc/PID/task
  for (;;) {
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, kPollInterval, [this] { return stop_; });
      stopping = stop_;
    }
    busy_.store(true, std::memory_order_seq_cst);
    const std::uint32_t causes = pending_.exchange(0, std::memory_order_seq_cst);
    if (causes != 0) {
      try {
        write_recording(causes);
      } catch (const std::exception& e) {
        spdlog::error("flight recorder: recording ({}) not written: {}", causes_text(causes, ','), e.what());
      }
    }
    busy_.store(false, std::memory_order_seq_cst);
    if (stopping) return;
  }
}

void FlightRecorder::write_recording(std::uint32_t causes) {
  std::vector<FrameRecord> frames;
  std::vector<LoopSampleRecord> samples;
  frames.reserve(frames_.capacity());
  samples.reserve(samples_.capacity());
  frames_.snapshot(frames);
  samples_.snapshot(samples);
  const auto window_ns = static_cast<std::int64_t>(settings_.window_s * 1e9);
  keep_window(frames, window_ns);
  keep_window(samples, window_ns);

  const std::int64_t now_ns = realtime_ns();
  std::string name = file_stamp_utc(now_ns) + "-" + causes_text(causes, '+');
  for (int n = 2; fs::exists(dir_ / name); ++n)
    name = file_stamp_utc(now_ns) + "-" + causes_text(causes, '+') + "-" + std::to_string(n);
  const fs::path final_dir = dir_ / name;
  const fs::path partial = dir_ / (kPartialPrefix + name);
  fs::remove_all(partial);
  fs::create_directories(partial);

  write_file_synced(partial / "frames.log", [&](std::FILE* out) {
    for (const FrameRecord& f : frames) write_candump_line(out, f, settings_.interface);
  });
  write_file_synced(partial / "samples.csv", [&](std::FILE* out) {
    std::fputs(kSampleColumns, out);
    for (const LoopSampleRecord& s : samples) write_sample_row(out, s);
  });
  nlohmann::json header = settings_.header;
  header["time"] = iso_utc(now_ns);
  header["time_unix_ns"] = now_ns;
  header["causes"] = nlohmann::json::array();
  for (DumpCause c : kAllCauses) {
    if ((causes & static_cast<std::uint32_t>(c)) != 0) header["causes"].push_back(to_string(c));
  }
  header["window_s"] = settings_.window_s;
  header["interface"] = settings_.interface;
  header["frames"] = frames.size();
  header["samples"] = samples.size();
  if (!frames.empty()) {
    header["frames_from"] = iso_utc(frames.front().time_unix_ns);
    header["frames_to"] = iso_utc(frames.back().time_unix_ns);
  }
  if (!samples.empty()) {
    header["samples_from"] = iso_utc(samples.front().time_unix_ns);
    header["samples_to"] = iso_utc(samples.back().time_unix_ns);
    header["model_version"] = samples.back().model_version;
  }
  const std::string header_text = header.dump(2) + "\n";
  write_file_synced(partial / "header.json", [&](std::FILE* out) { std::fputs(header_text.c_str(), out); });
  publish_directory(partial, final_dir);
  spdlog::info("flight recorder: {} written ({}, {} frames, {} samples)", final_dir.string(), causes_text(causes, ','),
               frames.size(), samples.size());
  prune();
  written_.fetch_add(1, std::memory_order_acq_rel);
  if (settings_.on_written) settings_.on_written(final_dir, causes_text(causes, '+'));
}

void FlightRecorder::prune() {
  std::vector<fs::path> recordings;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    if (entry.is_directory() && !entry.path().filename().string().starts_with(".")) recordings.push_back(entry.path());
  }
  std::sort(recordings.begin(), recordings.end());  // the names begin with their UTC time
  std::uint64_t total = 0;
  for (const auto& r : recordings) total += folder_bytes(r);
  std::size_t oldest = 0;
  // The newest recording stays even when it alone exceeds the size bound.
  while (recordings.size() - oldest > 1 &&
         (recordings.size() - oldest > settings_.max_recordings || total > settings_.max_total_bytes)) {
    total -= std::min(total, folder_bytes(recordings[oldest]));
    fs::remove_all(recordings[oldest]);
    spdlog::info("flight recorder: {} deleted (recorder.max_recordings / max_recordings_mb)",
                 recordings[oldest].string());
    ++oldest;
  }
}

}  // namespace afsd::recorder
