// Filling the DDS samples from the loop's state (docs/architecture.md section 3, the write phase).
// Pure copies on the loop thread: no allocation, no I/O; the loop pushes the samples to the bridge.
#pragma once

#include <cstdint>

#include "daemon/commands.hpp"
#include "daemon/control/control_policy.hpp"
#include "daemon/loop_drive.hpp"
#include "daemon/loop_parameters.hpp"
#include "daemon/rt/latency_stats.hpp"
#include "dds/samples.hpp"

namespace afsd::daemon {

// The loop's timing, as afsd/loop_health reports it.
struct LoopTiming {
  std::int64_t period_ns = 0;
  rt::LatencyHistogram wake_latency;  // against the absolute schedule
  rt::LatencyHistogram read_time;
  rt::LatencyHistogram update_time;
  rt::LatencyHistogram write_time;
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  bool fifo = false;  // SCHED_FIFO granted
  int rt_priority = 0;
  bool memory_locked = false;
};

// The digital twin's powder deposited over the run.
struct DepositedPowder {
  double deposited_g = 0.0;
  double travel_mm = 0.0;
};

// What the drives' intake dropped as junk since start (afsd/loop_health).
struct BusJunk {
  std::uint64_t pdo_length_errors = 0;
  std::uint64_t implausible_samples = 0;
  std::uint64_t emcy_junk = 0;
  std::uint64_t total() const { return pdo_length_errors + implausible_samples + emcy_junk; }
};

dds::BusState wire_bus_state(can::BusState state, bool simulated) noexcept;

// `velocity_target_rpm`: the output speed the drive was told this cycle.
dds::DriveStateSample drive_state_sample(const LoopDrive& drive, double velocity_target_rpm) noexcept;
dds::SetpointSample setpoint_sample(std::uint64_t cycle, dds::Lifecycle lifecycle, const OperatorSettings& settings,
                                    const control::Setpoint& setpoint, const control::PlantState& plant) noexcept;
// The model's prediction at the measured operating point, with the DEM calibration when it is for
// the powder in use.
dds::PredictionSample prediction_sample(const control::PlantState& plant, const OperatorSettings& settings,
                                        const LoopParameters& parameters, const feeder::Evaluation& prediction,
                                        std::uint32_t model_version, const ModelCalibration& calibration,
                                        const DepositedPowder& powder) noexcept;
dds::LoopHealthSample health_sample(const LoopTiming& timing, dds::BusState bus_state, const BusJunk& junk) noexcept;

}  // namespace afsd::daemon
