// The flight recorder (docs/recorder.md): the loop's last window of CAN frames (both directions) and
// of its own samples, kept in preallocated rings, written to the state directory by a thread of its
// own when something went wrong (a jam, a drive fault, a safe stop, SIGTERM after an alarm) or when
// the operator asks (`afsd-cmd dump`).
//
// Threading: on_frame() (the CANopen master's frame tap), record() and request_dump() run on the
// loop thread and never allocate, lock or block; request_dump() may be called from any thread. The
// writer thread copies the rings (rt::OverwriteRing::snapshot) while the loop keeps recording.
//
// A recording is one folder <state_dir>/recordings/<UTC time>-<cause>/ with
//   frames.log   candump's log format, `(sec.usec) IFACE ID#DATA R|T` (R received, T sent by the
//                daemon), which canplayer replays and log2asc converts; afsd-replay reads it
//   samples.csv  one row per loop cycle (the columns of LoopSampleRecord, a header line first)
//   header.json  time, causes, config file and hash, model version, versions, node IDs, counts
// written under a temporary name and renamed into place, so a reader sees all of it or nothing. The
// recordings are bounded by count and total size; the oldest are deleted first.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "daemon/rt/overwrite_ring.hpp"
#include "drivers/canopen/master.hpp"

namespace afsd::recorder {

// Why a recording is written; several may come together (a jam that trips the drive).
enum class DumpCause : std::uint32_t {
  kJam = 1u << 0,
  kFault = 1u << 1,
  kSafeStop = 1u << 2,
  kSigtermAfterAlarm = 1u << 3,
  kOperator = 1u << 4,  // afsd-cmd dump
};
// "jam", "fault", "safe_stop", "sigterm_after_alarm", "operator"
const char* to_string(DumpCause cause);

// One CAN frame as the tap saw it; time is CLOCK_REALTIME when the master took or sent it.
struct FrameRecord {
  std::int64_t time_unix_ns = 0;
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  bool extended = false;
  bool rtr = false;
  bool sent = false;  // by the daemon (T); else received (R)
  std::array<std::uint8_t, 8> data{};
};

// One loop cycle. The text fields point at static names (to_string() of the loop's enums).
struct LoopSampleRecord {
  std::int64_t time_unix_ns = 0;
  std::uint64_t cycle = 0;
  const char* lifecycle = "";
  bool enabled = false;
  double omega_asked_rpm = 0.0;
  double omega_cmd_rpm = 0.0;
  double omega_rpm = 0.0;  // measured
  double u_asked_mm_s = 0.0;
  double u_cmd_mm_s = 0.0;
  double u_mm_s = 0.0;  // measured
  double screw_torque_percent = 0.0;
  double traverse_torque_percent = 0.0;
  double rf = 0.0;
  double rf_crit = 0.0;
  double margin = 0.0;
  const char* clamp_reason = "";
  const char* jam_phase = "";
  const char* screw_state = "";
  const char* traverse_state = "";
  std::uint32_t model_version = 0;
  double deposited_g = 0.0;
};

struct FlightRecorderSettings {
  std::filesystem::path state_dir;  // recordings go to state_dir / "recordings"
  double window_s = 30.0;
  std::size_t max_recordings = 20;
  std::uint64_t max_total_bytes = 512ull << 20;
  double loop_rate_hz = 500.0;     // sizes the sample ring: window_s of cycles
  double sync_rate_hz = 500.0;     // sizes the frame ring (see frame_capacity())
  std::string interface = "can0";  // the interface name written into frames.log
  // Fixed part of header.json (config file and hash, versions, node IDs); the recorder adds time,
  // causes, model version and counts.
  nlohmann::json header;
  // Called on the writer thread after each recording (path, causes); e.g. the event log.
  std::function<void(const std::filesystem::path&, const std::string&)> on_written;
};

// Frames the ring holds: window_s of traffic at 20 frames per SYNC (SYNC, two drives' RPDOs and
// TPDOs) plus 2000 frames/s of heartbeats, EMCY, SDO and anything else. A bus flooded beyond that
// leaves a recording shorter than window_s (header.json says which span it covers).
std::size_t frame_capacity(const FlightRecorderSettings& settings);

class FlightRecorder final : public canopen::FrameObserver {
 public:
  // Setup: allocates both rings, creates state_dir/recordings (throws std::filesystem_error when
  // it cannot), removes temporaries a crash left there, starts the writer thread.
  explicit FlightRecorder(FlightRecorderSettings settings);
  // Writes a recording still requested, then stops the writer.
  ~FlightRecorder() override;
  FlightRecorder(const FlightRecorder&) = delete;
  FlightRecorder& operator=(const FlightRecorder&) = delete;

  // Loop thread: the master's frame tap and one sample per cycle. A received frame keeps its
  // reception time (SocketCAN's kernel timestamp); a sent one gets the time of the cycle that sent
  // it, given by begin_cycle() (CLOCK_REALTIME, ns), so the loop reads the clock once per cycle, not
  // once per frame. Frames before the first cycle (the boot's first NMT) read the clock.
  void begin_cycle(std::int64_t cycle_unix_ns) noexcept { cycle_unix_ns_ = cycle_unix_ns; }
  void on_frame(const can::Frame& frame, canopen::FrameDirection direction) noexcept override;
  void record(const LoopSampleRecord& sample) noexcept { samples_.push(sample); }

  // Any thread, wait-free: asks the writer for a recording. Requests that arrive before it has
  // taken the rings go into the same recording.
  void request_dump(DumpCause cause) noexcept;

  // Non-real-time: returns once every recording requested before the call is written (or failed).
  void flush() const;

  std::uint64_t recordings_written() const noexcept { return written_.load(std::memory_order_acquire); }
  std::filesystem::path recordings_dir() const { return dir_; }

 private:
  void run();
  void write_recording(std::uint32_t causes);
  void prune();

  FlightRecorderSettings settings_;
  std::filesystem::path dir_;
  rt::OverwriteRing<FrameRecord> frames_;
  rt::OverwriteRing<LoopSampleRecord> samples_;
  std::atomic<std::uint32_t> pending_{0};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<bool> busy_{false};   // the writer is taking or writing a request
  std::int64_t cycle_unix_ns_ = 0;  // loop thread only; 0 until the first cycle
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread writer_;
};

}  // namespace afsd::recorder
