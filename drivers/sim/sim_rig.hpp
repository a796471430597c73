// The simulated rig: a screw drive and a traverse drive, coupled as on the machine. The screw's
// load torque comes from the feeder model (models/feeder) at the traverse speed U the traverse drive
// is actually running at, so U dropping raises RF and the screw torque at once.
//
// Screw load (ScrewLoad): torque = idle + rise * r / (1 - r) with r = RF / RF_crit, i.e. steep as
// RF nears RF_crit; past RF_crit the screw jams: the output stalls forward and the torque sits at
// the drive's limit, so the drive raises AL006 after its overload time; the jam stays until the
// screw has turned backwards by jam_clear_reverse_angle_deg (the paper's clearing manoeuvre).
//
// For the daemon's `can.interface: sim` mode: open two endpoints of an InProcessBus for the drives
// and one for the master, build a SimRig on the two, and run it in a SimRigThread.
#pragma once

#include <atomic>
#include <chrono>
#include <thread>

#include "drivers/sim/sim_drive.hpp"
#include "models/feeder/feeder_model.hpp"

namespace afsd::sim {

struct ScrewLoadConfig {
  double gap_mm = 3.0;
  double screw_gear_ratio = 1.0;     // motor rev per screw rev
  double traverse_gear_ratio = 1.0;  // motor rev per traverse output rev
  double traverse_lead_mm_per_rev = 5.0;
  double idle_torque_percent = 5.0;   // empty-running friction
  double torque_rise_percent = 10.0;  // torque at RF = RF_crit / 2, above idle
  double jam_torque_percent = 300.0;  // what a jammed screw asks for (the drive clips it)
  double jam_clear_reverse_angle_deg = 180.0;
};

class ScrewLoad final : public Load {
 public:
  ScrewLoad(const feeder::FeederModel& model, const ScrewLoadConfig& config, const SimDrive& traverse);
  State update(double motor_rpm, double dt_s) override;

  bool jammed() const { return jammed_; }
  double rf() const { return rf_; }
  double traverse_speed_mm_s() const;

 private:
  const feeder::FeederModel& model_;
  ScrewLoadConfig config_;
  const SimDrive& traverse_;
  bool jammed_ = false;
  double reversed_deg_ = 0.0;
  double rf_ = 0.0;
};

struct RigConfig {
  SimDriveConfig screw;     // node_id 1 by default
  SimDriveConfig traverse;  // node_id 2 by default
  ScrewLoadConfig screw_load;
  double traverse_friction_torque_percent = 10.0;
  RigConfig() { traverse.node_id = 2; }
};

class SimRig {
 public:
  // The model must outlive the rig.
  SimRig(can::CanBus& screw_bus, can::CanBus& traverse_bus, const RigConfig& config, const feeder::FeederModel& model);

  void step(TimePoint now) {
    traverse_.step(now);
    screw_.step(now);
  }
  SimDrive& screw() { return screw_; }
  SimDrive& traverse() { return traverse_; }
  const ScrewLoad& screw_load() const { return screw_load_; }
  ScrewLoad& screw_load() { return screw_load_; }

 private:
  FrictionLoad traverse_load_;
  SimDrive traverse_;
  ScrewLoad screw_load_;
  SimDrive screw_;
};

// Runs SimRig::step() every period on its own thread (absolute-time sleeps) until stopped.
class SimRigThread {
 public:
  // rt_priority > 0: the thread runs SCHED_FIFO at it when permitted (else as it is): drives are
  // hardware that keeps its timing, and a simulation starved by the host's other work for a quarter
  // of a second looks like two drives that lost their heartbeat (the soak saw it under load).
  SimRigThread(SimRig& rig, std::chrono::microseconds period, int rt_priority = 0);
  ~SimRigThread();
  SimRigThread(const SimRigThread&) = delete;
  SimRigThread& operator=(const SimRigThread&) = delete;
  void stop();

 private:
  SimRig& rig_;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

}  // namespace afsd::sim
