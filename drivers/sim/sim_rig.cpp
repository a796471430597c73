#include "drivers/sim/sim_rig.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cmath>

namespace afsd::sim {

ScrewLoad::ScrewLoad(const feeder::FeederModel& model, const ScrewLoadConfig& config, const SimDrive& traverse)
    : model_(model), config_(config), traverse_(traverse) {}

double ScrewLoad::traverse_speed_mm_s() const {
  return traverse_.motor_rpm() / config_.traverse_gear_ratio / 60.0 * config_.traverse_lead_mm_per_rev;
}

Load::State ScrewLoad::update(double motor_rpm, double dt_s) {
  const double screw_rpm = motor_rpm / config_.screw_gear_ratio;
  // Only forward feeding pushes powder into the gap; the traverse direction does not matter for it.
  rf_ = model_.rf({std::abs(traverse_speed_mm_s()), std::max(screw_rpm, 0.0), config_.gap_mm});
  const double r = rf_ / model_.powder().rf_crit;
  if (!jammed_ && r > 1.0) {
    jammed_ = true;
    reversed_deg_ = 0.0;
  }
  if (jammed_) {
    if (screw_rpm < 0.0) {
      reversed_deg_ += -screw_rpm / 60.0 * 360.0 * dt_s;
      if (reversed_deg_ >= config_.jam_clear_reverse_angle_deg) jammed_ = false;
      return {config_.idle_torque_percent, false};
    }
    return {config_.jam_torque_percent, true};
  }
  if (screw_rpm == 0.0) return {0.0, false};
  const double torque = config_.idle_torque_percent + config_.torque_rise_percent * r / (1.0 - r);
  return {std::min(torque, config_.jam_torque_percent), false};
}

SimRig::SimRig(can::CanBus& screw_bus, can::CanBus& traverse_bus, const RigConfig& config,
               const feeder::FeederModel& model)
    : traverse_load_(config.traverse_friction_torque_percent),
      traverse_(traverse_bus, config.traverse, traverse_load_),
      screw_load_(model, config.screw_load, traverse_),
      screw_(screw_bus, config.screw, screw_load_) {
  // Each drive's endpoint drops, in the kernel on SocketCAN, every frame whose low seven bits are
  // the other drive's node ID: that drive's PDOs, SDO answers, EMCYs and heartbeat, and the
  // master's PDOs and SDOs to it. A drive reads none of them, as a node's acceptance filter would
  // not pass them; afsd-sim-drive wakes for half the frames (docs/hil.md).
  const auto ignore_node = [](can::CanBus& bus, canopen::NodeId other) {
    const can::Filter not_other{other, 0x7F, true};
    bus.set_filters(std::span<const can::Filter>(&not_other, 1));
  };
  ignore_node(screw_bus, config.traverse.node_id);
  ignore_node(traverse_bus, config.screw.node_id);
}

SimRigThread::SimRigThread(SimRig& rig, std::chrono::microseconds period, int rt_priority) : rig_(rig) {
  thread_ = std::thread([this, period, rt_priority] {
    if (rt_priority > 0) {
      sched_param param{};
      param.sched_priority = rt_priority;
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);  // refused: runs as it is
    }
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    while (running_.load(std::memory_order_relaxed)) {
      rig_.step(std::chrono::steady_clock::now());
      next.tv_nsec += static_cast<long>(std::chrono::nanoseconds(period).count());
      while (next.tv_nsec >= 1'000'000'000L) {
        next.tv_nsec -= 1'000'000'000L;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
  });
}

SimRigThread::~SimRigThread() { stop(); }

void SimRigThread::stop() {
  running_.store(false, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

}  // namespace afsd::sim
