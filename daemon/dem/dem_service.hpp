// The daemon's DEM twin (docs/dem-twin.md, "The daemon's DEM thread"; docs/architecture.md
// section 2): a background thread at the lowest priority that follows the loop's operating point,
// runs the feeder DEM case there, publishes each result on afsd/dem_result, keeps a table of results
// and refits the model's MFR coefficients from it (and from the measured points of
// dem.measured_points_file) with models/feeder/calibration.hpp, which refits a coefficient only from
// dem.calibration_min_points_per_branch points on its branch and a change larger than its standard
// error; the log says what was fitted, from how many points, or why not.
//
// Hand-offs with the real-time loop, all wait-free for the loop:
//   in:  the loop's status seqlock (measured U, omega, gap in use, powder, RF / RF_crit there);
//   out: FeederLoop::calibration_input() (a TripleBuffer; this thread is its only writer) and
//        FeederLoop::push_alarm() (an SPSC queue; this thread is its only producer), and the bridge's
//        DEM result queue (this thread is its only producer).
// The loop never waits for this thread. Any failure here (an exception, the thread ending early)
// raises alarm 0xA050 and ends the thread; the daemon goes on with the model alone.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "config/feeder_config.hpp"
#include "config/measured_points.hpp"
#include "daemon/dds/dds_bridge.hpp"
#include "daemon/dem/dem_runner.hpp"
#include "daemon/feeder_loop.hpp"

namespace afsd::daemon {

// What the DEM thread is doing, for the systemd STATUS= line (`systemctl status`) and tests.
struct DemActivity {
  bool running = false;            // a point (or the settle before the first) is being simulated
  std::uint64_t points_begun = 0;  // points begun since start, the running one included
  bool operator==(const DemActivity&) const = default;
};

// One finished operating point, as the table keeps it.
struct DemTableEntry {
  std::string powder_name;
  dem::FeederResult result;
  bool model_jam_predicted = false;  // the loop's model at that point: RF > RF_crit
};

class DemService {
 public:
  // Most results kept; the oldest go first (a long run at many points stays bounded).
  static constexpr std::size_t kMaxTableEntries = 512;
  // The point must hold this long (within half the rerun thresholds) before it is run: a ramp or a
  // jam-clearing manoeuvre is not an operating point.
  static constexpr double kSteadyS = 1.0;
  static constexpr double kPollS = 0.1;

  // Starts the thread (dem.mode thread or remote; off starts nothing and is not constructed). The loop
  // and the bridge must outlive the service. `measured` are the config's measured points (loaded and
  // validated by the caller before anything starts: a bad file is a config error).
  DemService(const config::FeederConfig& config, std::vector<config::MeasuredPoint> measured, FeederLoop& loop,
             dds::DdsBridge& bridge);
  ~DemService();  // request_stop() and join
  DemService(const DemService&) = delete;
  DemService& operator=(const DemService&) = delete;

  // Sets the cancel flag (a running point stops at its next chunk of steps, a settle too) and wakes
  // the thread; join happens in the destructor.
  void request_stop();

  // Wait-free; any thread.
  DemActivity activity() const noexcept { return {running_.load(), points_begun_.load()}; }

 private:
  void run();
  void follow_loop();
  DemRun run_counted(const config::FeederConfig& case_config, const dem::FeederPoint& point);  // activity() too
  bool point_due(const LoopStatus& status, std::chrono::steady_clock::time_point now);
  void handle(const std::string& powder, const DemRun& run, bool model_jam_predicted, const LoopStatus& status);
  void calibrate(const std::string& powder);
  void report_failure(const std::string& why);  // alarm 0xA050 unless stopping
  void raise(dds::AlarmSeverity severity, std::uint32_t code, const char* field, const std::string& message);
  bool sleep_s(double seconds);  // false when stopping

  config::FeederConfig config_;
  FeederLoop& loop_;
  dds::DdsBridge& bridge_;
  std::unique_ptr<DemRunner> runner_;
  LoopParameters powders_;                       // every powder's physics and (refitted) coefficients
  std::vector<config::MeasuredPoint> measured_;  // for config_.powder
  std::vector<DemTableEntry> table_;
  std::uint64_t next_case_id_ = 1;
  std::uint32_t calibration_version_ = 0;
  // Per powder (same index as powders_): where its coefficients come from and RF_crit(DEM).
  std::array<ModelCalibration, LoopParameters::kMaxPowders> calibrated_{};

  // Point tracking (DEM thread).
  bool have_candidate_ = false;
  dem::FeederPoint candidate_;
  std::string candidate_powder_;
  std::chrono::steady_clock::time_point candidate_since_;
  bool have_last_run_ = false;
  dem::FeederPoint last_run_;
  std::string last_run_powder_;
  std::set<std::string> refused_powders_;  // their bed is too large (dem.max_bed_particles): skipped

  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> points_begun_{0};
  std::atomic<bool> stop_{false};  // also the FeederHooks cancel flag
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::thread thread_;
};

}  // namespace afsd::daemon
