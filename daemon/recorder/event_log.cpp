#include "daemon/recorder/event_log.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "daemon/recorder/atomic_file.hpp"
#include "daemon/recorder/time_text.hpp"

namespace afsd::recorder {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kCurrentName = "events.jsonl";

fs::path rotated_name(const fs::path& dir, std::size_t n) { return dir / ("events." + std::to_string(n) + ".jsonl"); }

// The object of an SDO command: node, "0x6083:0" and the data type.
void add_sdo_object(json& j, const dds::CommandSample& c) {
  char object[16];
  std::snprintf(object, sizeof object, "0x%04X:%u", c.sdo_index, c.sdo_sub);
  j["node_id"] = c.node_id;
  j["object"] = object;
  j["type"] = dds::to_string(c.sdo_type);
}

// A loop event as its JSON line's fields (the writer thread: allocation is fine here).
struct ToJson {
  json operator()(const AlarmEvent& e) const {
    const dds::AlarmSample& a = e.alarm;
    return {{"kind", "alarm"},
            {"alarm_id", a.alarm_id},
            {"severity", dds::to_string(a.severity)},
            {"code", a.code},
            {"source", a.source.data},
            {"field", a.field.data},
            {"message", a.message.data},
            {"active", a.active}};
  }
  json operator()(const CommandEvent& e) const {
    const dds::CommandSample& c = e.command;
    json j{{"kind", "command"},
           {"command_id", c.command_id},
           {"sender", c.sender.data},
           {"sender_guid", c.sender_guid.data},
           {"command", dds::to_string(c.kind)},
           {"accepted", e.accepted}};
    switch (c.kind) {
      case dds::CommandKind::kSet:
        j["target_mode"] = dds::to_string(c.target_mode);
        if (c.target_mode == dds::TargetMode::kOmega) j["omega_target_rpm"] = c.omega_target_rpm;
        if (c.target_mode == dds::TargetMode::kMfr) j["mfr_target_g_s"] = c.mfr_target_g_s;
        if (c.u_target_given) j["u_target_mm_s"] = c.u_target_mm_s;
        break;
      case dds::CommandKind::kSetGap: j["gap_mm"] = c.gap_mm; break;
      case dds::CommandKind::kSetPowder: j["powder_name"] = c.powder_name.data; break;
      case dds::CommandKind::kAckAlarm: j["alarm_code"] = c.alarm_code; break;
      case dds::CommandKind::kSdoRead:
      case dds::CommandKind::kSdoWrite:
        add_sdo_object(j, c);
        if (c.kind == dds::CommandKind::kSdoWrite) j["value"] = c.sdo_value;
        break;
      case dds::CommandKind::kNmtReset: j["node_id"] = c.node_id; break;
      default: break;
    }
    if (!e.accepted) {
      j["field"] = e.field.data;
      j["reason"] = e.reason.data;
    }
    return j;
  }
  json operator()(const SdoEvent& e) const {
    const dds::CommandSample& c = e.command;
    json j{{"kind", "sdo"},
           {"command_id", c.command_id},
           {"sender", c.sender.data},
           {"sender_guid", c.sender_guid.data},
           {"command", dds::to_string(c.kind)},
           {"done", e.done}};
    add_sdo_object(j, c);
    if (c.kind == dds::CommandKind::kSdoWrite) j["value"] = c.sdo_value;
    if (e.done && c.kind == dds::CommandKind::kSdoRead) {
      j["value"] = e.value;
      j["size"] = e.size;
    }
    if (!e.done) {
      char code[16];
      std::snprintf(code, sizeof code, "0x%08X", e.abort_code);
      j["abort_code"] = code;
      j["abort_text"] = e.abort_text.data;
    }
    return j;
  }
  json operator()(const LifecycleEvent& e) const {
    json j{{"kind", "lifecycle"}, {"from", e.from}, {"to", e.to}};
    if (e.reason.data[0] != '\0') j["reason"] = e.reason.data;
    return j;
  }
  json operator()(const CalibrationEvent& e) const {
    return {{"kind", "calibration"},
            {"version", e.version},
            {"powder", e.powder_name.data},
            {"phi_gap", e.phi_gap},
            {"phi_screw_eta", e.phi_screw_eta},
            {"model_version", e.model_version}};
  }
  json operator()(const ParametersEvent& e) const {
    return {{"kind", "parameters"},
            {"version", e.version},
            {"powder", e.powder_name.data},
            {"gap_mm", e.gap_mm},
            {"model_version", e.model_version}};
  }
};

std::vector<json> read_file_events(const fs::path& file, std::int64_t since_unix_ns, std::size_t* skipped) {
  std::vector<json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("time_unix_ns") || !j["time_unix_ns"].is_number()) {
      if (skipped != nullptr) ++*skipped;
      continue;
    }
    if (j["time_unix_ns"].get<std::int64_t>() >= since_unix_ns) out.push_back(std::move(j));
  }
  return out;
}

}  // namespace

std::vector<fs::path> event_log_files(const fs::path& state_dir) {
  std::vector<std::pair<std::size_t, fs::path>> rotated;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(state_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with("events.") || !name.ends_with(".jsonl") || name == kCurrentName) continue;
    const std::string number = name.substr(7, name.size() - 7 - 6);
    if (number.empty() || number.find_first_not_of("0123456789") != std::string::npos) continue;
    rotated.emplace_back(std::stoul(number), entry.path());
  }
  std::sort(rotated.begin(), rotated.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<fs::path> out;
  out.reserve(rotated.size() + 1);
  for (auto& [n, p] : rotated) out.push_back(p);
  if (fs::exists(state_dir / kCurrentName, ec)) out.push_back(state_dir / kCurrentName);
  return out;
}

std::vector<json> read_events(const fs::path& state_dir, std::int64_t since_unix_ns, std::size_t* skipped_lines) {
  if (skipped_lines != nullptr) *skipped_lines = 0;
  std::vector<json> out;
  for (const fs::path& file : event_log_files(state_dir)) {
    std::vector<json> events = read_file_events(file, since_unix_ns, skipped_lines);
    out.insert(out.end(), std::make_move_iterator(events.begin()), std::make_move_iterator(events.end()));
  }
  return out;
}

PreviousRun read_previous_run(const fs::path& state_dir, std::size_t count) {
  PreviousRun run;
  const std::vector<fs::path> files = event_log_files(state_dir);
  // The newest file with an event in it (a rotation may have left events.jsonl empty).
  for (auto file = files.rbegin(); file != files.rend(); ++file) {
    std::vector<json> events = read_file_events(*file, 0, nullptr);
    if (events.empty()) continue;
    run.found = true;
    const json& last = events.back();
    run.clean = last.value("kind", "") == "daemon" && last.value("event", "") == "stopped";
    const std::size_t from = events.size() > count ? events.size() - count : 0;
    run.last_events.assign(events.begin() + static_cast<std::ptrdiff_t>(from), events.end());
    break;
  }
  return run;
}

EventLog::EventLog(EventLogSettings settings) : settings_(std::move(settings)) {
  fs::create_directories(settings_.state_dir);
  open_file();
  writer_ = std::thread([this] { run(); });
}

EventLog::~EventLog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  writer_.join();
  if (fd_ >= 0) ::close(fd_);
}

void EventLog::open_file() {
  const fs::path file = path();
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
  if (fd_ < 0) throw std::runtime_error("event log: cannot open " + file.string() + ": " + std::strerror(errno));
  struct stat st {};
  file_bytes_ = ::fstat(fd_, &st) == 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
  sync_directory(settings_.state_dir);  // the file's name survives a power loss too
}

bool EventLog::push(const LoopEvent& event) noexcept {
  if (queue_.try_push(event)) return true;
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void EventLog::append(const std::string& kind, json fields) {
  fields["kind"] = kind;
  fields["time_unix_ns"] = realtime_ns();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    appended_.push_back(std::move(fields));
  }
}

void EventLog::run() {
  pthread_setname_np(pthread_self(), "afsd-events");  // for top -H and /proc/PID/task
  const auto interval = std::chrono::milliseconds(settings_.fsync_interval_ms);
  auto next = std::chrono::steady_clock::now() + interval;
  for (;;) {
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_until(lock, next, [this] { return stop_; });
      stopping = stop_;
    }
    // On a schedule, so a slow disk delays one batch rather than stretching every interval.
    next += interval;
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now + interval;
    try {
      write_batch();
    } catch (const std::exception& e) {
      spdlog::error("event log: {}", e.what());
    }
    if (stopping) return;
  }
}

void EventLog::write_batch() {
  std::vector<json> batch;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    batch.swap(appended_);
  }
  LoopEvent e;
  while (queue_.try_pop(e)) {
    json j = std::visit(ToJson{}, e.what);
    j["time_unix_ns"] = e.time_unix_ns;
    batch.push_back(std::move(j));
  }
  const std::uint64_t dropped = dropped_.load(std::memory_order_acquire);
  if (dropped != dropped_reported_) {
    batch.push_back({{"kind", "event_log"},
                     {"time_unix_ns", realtime_ns()},
                     {"dropped_events", dropped - dropped_reported_},
                     {"message", "the loop's event queue was full: these events are lost"}});
    spdlog::warn("event log: {} events lost (queue full)", dropped - dropped_reported_);
    dropped_reported_ = dropped;
  }
  if (batch.empty()) return;
  std::stable_sort(batch.begin(), batch.end(), [](const json& a, const json& b) {
    return a["time_unix_ns"].get<std::int64_t>() < b["time_unix_ns"].get<std::int64_t>();
  });
  std::string text;
  for (json& j : batch) {
    j["seq"] = ++sequence_;
    j["time"] = iso_utc(j["time_unix_ns"].get<std::int64_t>());
    text += j.dump();
    text += '\n';
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error(std::string("cannot write ") + path().string() + ": " + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd_) != 0) {
    throw std::runtime_error(std::string("cannot fsync ") + path().string() + ": " + std::strerror(errno));
  }
  file_bytes_ += text.size();
  synced_.fetch_add(batch.size(), std::memory_order_acq_rel);
  if (file_bytes_ >= settings_.rotate_bytes) rotate();
}

void EventLog::rotate() {
  ::close(fd_);
  fd_ = -1;
  std::error_code ec;
  fs::remove(rotated_name(settings_.state_dir, settings_.rotated_files), ec);
  for (std::size_t n = settings_.rotated_files; n > 1; --n) {
    const fs::path from = rotated_name(settings_.state_dir, n - 1);
    if (fs::exists(from, ec)) fs::rename(from, rotated_name(settings_.state_dir, n));
  }
  fs::rename(path(), rotated_name(settings_.state_dir, 1));
  open_file();
}

}  // namespace afsd::recorder
