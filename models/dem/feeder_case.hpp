// The screw-feeder DEM case of the paper's section 2.2 (Fig. 5): funnel, screw, moving base, powder.
// docs/dem-twin.md describes the case, its probes and which values are assumed.
//
// Frame: the feeder's. z up along the screw axis, origin on the axis at the funnel outlet, which is
// the funnel's flat annular bottom face (the end of its wall, funnel_wall_thickness_mm wide): the gap
// delta is measured from that face to the base, as on the rig with feeler gauges. The base plate
// lies at z = -delta and moves at -U along x under the funnel (the funnel travels at +U over the
// base). The screw's bottom end sits screw_bottom_above_outlet_mm above the outlet and turns at omega
// (positive: the blade pushes powder down, towards the outlet).
//
// The bed is poured and settled once per rig and powder with the outlet closed (the base plate at
// z = 0); every operating point starts from that settled state by lowering the base to -delta,
// so one settled bed serves every gap, speed and traverse rate (daemon/dem caches it).
//
// Deposited powder stays on the moving base and travels away with it: it is counted as delivered
// (mass flow, Eq. 14) once it has left the funnel's footprint downstream, and removed
// removal_downstream_mm further on. Nothing is removed at the sides of the outlet, so the deposited
// layer confines the outlet as it does on the rig.
//
// Probes (section 2.2.1, Fig. 5b; Eq. 10): cell I, 18 mm diameter and 4 mm high, directly under the
// screw's bottom end (for the contracting outlet an equivalent narrower cell, see cell_1()); cell II,
// 18 mm diameter and 8 mm high, the screw's last pitch above its bottom end, over the whole cell
// (Eq. 10's V_cell) and over the free volume (cell minus screw). A run stops at duration_s or, with
// until_steady, once the running means have reached a plateau (plateau.hpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "models/dem/engine.hpp"
#include "models/dem/insertion.hpp"
#include "models/dem/material.hpp"
#include "models/dem/size_distribution.hpp"
#include "models/dem/walls.hpp"

namespace afsd::dem {

enum class Outlet { kStraight, kContracting };

// The rig's geometry (lengths in mm, as in the daemon's config rig: and dem: sections).
struct FeederRig {
  double funnel_inner_diameter_mm = 20.0;  // D_i
  double blade_diameter_mm = 16.0;         // D_b
  double shaft_diameter_mm = 8.0;          // D_s
  double pitch_mm = 8.0;                   // p
  double blade_thickness_mm = 2.0;         // t_s
  double funnel_wall_thickness_mm = 2.0;   // the outlet's annular bottom face runs from D_i to D_i + 2 t_w
  double screw_bottom_above_outlet_mm = 4.0;
  double blade_turns = 3.0;      // blade length in pitches, from the screw's bottom end up
  double fill_height_mm = 28.0;  // bed level above the outlet the top feed keeps
  Outlet outlet = Outlet::kStraight;
  // Contracting outlet (section 4, Fig. 20a): the funnel narrows as a cone from D_i at the screw's
  // bottom end to this diameter at the outlet.
  double contracting_outlet_diameter_mm = 12.0;
};

// The powder: its size distribution (ten classes by mass from D10/D50/D90, as Fig. 5a) and contact
// material (Table 2 unless the powder says otherwise; density is the powder's).
struct FeederPowder {
  std::string name = "A";
  double d10_mm = 0.82, d50_mm = 0.91, d90_mm = 1.02;
  Material material = table2_material();
};

struct FeederSettings {
  double duration_s = 1.5;                  // simulated time per operating point, the most with until_steady
  double transient_s = 0.1;                 // start-up skipped by every average
  bool until_steady = true;                 // stop once the running means reach a plateau (plateau.hpp)
  double steady_window_s = 0.2;             // the plateau rule compares the means of the last two such windows
  double steady_tolerance_fraction = 0.05;  // ... steady when MFR and base force differ by less than this share
  double steady_phi_tolerance = 0.005;      // ... and cell I packing by less than this
  double phi_jam = 0.6;                     // jammed: time-averaged cell I packing fraction above this
  double loaded_particle_force_n = 2.0;     // a particle "carries" a contact force above this (Fig. 11: 2 N)
  double sample_interval_s = 1e-3;          // probes sampled this often
  double feed_interval_s = 5e-3;            // the funnel is topped up this often
  double removal_downstream_mm = 2.0;       // delivered powder is removed this far downstream of the funnel's footprint
  double settle_time_s = 0.04;  // per pour of the settling (pours until one adds < 3 %, then half of it after the trim)
  double rayleigh_fraction = 0.2;
  int threads = 1;
  std::uint64_t seed = 1;
  // A bed that would need more particles is refused before it is poured (estimated_bed_particles):
  // a fine powder at its real size (powder C, D50 0.098 mm: millions) would settle for hours.
  std::size_t max_bed_particles = 100000;
};

struct FeederPoint {
  double u_mm_s = 20.0;
  double omega_rpm = 100.0;
  double gap_mm = 3.0;
};

enum class StopReason { kSteady, kDuration, kCancelled };
const char* to_string(StopReason reason);

// Every average, minimum and maximum is over the averaging window [averaged_from_s, averaged_to_s]:
// the last two plateau windows when the run stopped steady, else everything after the transient.
struct FeederResult {
  FeederPoint point;
  double mfr_g_s = 0.0;
  double nmfr_mm_s = 0.0;     // Eq. (14): MFR / (pi/4 rho_p (D_i^2 - D_s^2))
  double mfr_eq12_g_s = 0.0;  // Eq. (12)'s take-away at phi_th 0.5: rho_p U (delta - d_p) D_i phi_th
  double phi_cell1_mean = 0.0, phi_cell1_min = 0.0, phi_cell1_max = 0.0;  // Eq. (10), cell I
  double phi_cell2_mean = 0.0, phi_cell2_min = 0.0, phi_cell2_max = 0.0;  // cell II over its whole volume
  double phi_cell2_free_mean = 0.0;  // cell II over its free volume (the cell minus the screw in it)
  double cell1_volume_mm3 = 0.0, cell2_volume_mm3 = 0.0, cell2_free_volume_mm3 = 0.0;
  double base_force_ratio_mean = 0.0;  // vertical force on the base / weight of the bed at t = 0 (Fig. 12)
  double base_force_ratio_max = 0.0;
  double base_force_n_mean = 0.0, base_force_n_max = 0.0;  // the same force in newtons
  double bed_weight_n = 0.0;                               // the weight it is normalised by
  double screw_torque_n_m_mean = 0.0;                      // about the screw axis, resisting the turning (positive)
  double loaded_particles_mean = 0.0;  // particles a contact presses with more than loaded_particle_force_n
  std::size_t loaded_particles_max = 0;
  bool jammed = false;  // the verdict: phi_cell1_mean > phi_jam (section 3.1.2)
  StopReason stopped_by = StopReason::kDuration;
  double transient_s = 0.0;  // skipped by the averages
  double averaged_from_s = 0.0, averaged_to_s = 0.0;
  double measured_s = 0.0;    // averaged_to_s - averaged_from_s
  double outflow_g = 0.0;     // delivered in the averaging window
  std::size_t particles = 0;  // in the engine at the end
  std::uint64_t steps = 0;
  double dt_s = 0.0;
  double wall_s = 0.0;
  double particle_steps_per_s = 0.0;
  bool cancelled = false;  // stopped early by the cancel flag; averages cover what ran
};

// One probe sample (every sample_interval_s, the transient included), for time series.
struct FeederSample {
  double time_s = 0.0;
  double phi_cell1 = 0.0, phi_cell2 = 0.0;
  double base_force_ratio = 0.0;
  double screw_torque_n_m = 0.0;
  double delivered_g = 0.0;          // counted outflow since the start, transient included
  std::size_t loaded_particles = 0;  // a contact presses with more than loaded_particle_force_n
  std::size_t particles = 0;
};

// Called between chunks of steps (never inside one): for VTK snapshots, CSV series, progress lines.
struct FeederHooks {
  std::function<void(const FeederSample&)> on_sample;
  double snapshot_every_s = 0.0;  // 0: no snapshots
  std::function<void(const Engine&, double time_s)> on_snapshot;
  std::function<void(double simulated_s, double total_s, double particle_steps_per_s)> on_progress;
  const std::atomic<bool>* cancel = nullptr;  // set: stop at the next chunk boundary
};

// Thrown by FeederCase::settle when its cancel flag is set (a daemon shutting down mid-settle).
struct Cancelled : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Thrown by FeederCase::settle for a bed estimated to need more than max_bed_particles: the message
// names the powder, the estimate and dem.max_bed_particles. The case cannot run for that powder;
// others still can.
struct BedTooLarge : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

class FeederCase {
 public:
  // Throws std::invalid_argument naming the field for an impossible rig (blade wider than the funnel,
  // shaft not inside the blade, blade thicker than the pitch, contracting outlet narrower than a
  // particle, ...).
  FeederCase(FeederRig rig, FeederPowder powder, FeederSettings settings);

  const FeederRig& rig() const { return rig_; }
  const FeederPowder& powder() const { return powder_; }
  const FeederSettings& settings() const { return settings_; }
  const SizeDistribution& sizes() const { return sizes_; }

  // An engine with the case's walls (base, funnel, screw) and no particles; the base at z = -gap.
  std::unique_ptr<Engine> make_engine(double gap_mm) const;
  // Pours the bed into a make_engine(0) engine (outlet closed) in pours until it reaches the fill
  // level, and lets it settle. `cancel` set: stops between chunks of steps and throws Cancelled (the
  // bed is unfinished).
  // Throws BedTooLarge when the bed would need more than max_bed_particles.
  void settle(Engine& engine, const std::atomic<bool>* cancel = nullptr) const;
  // Particles of a bed up to the fill level: the funnel's volume there, less nothing for the screw,
  // at packing fraction 0.6 (between random loose and close packing), over the mean particle volume.
  // An upper estimate of the count settle() pours, for refusing a bed before pouring it.
  double estimated_bed_particles() const;
  // Throws BedTooLarge when estimated_bed_particles() is above max_bed_particles.
  void check_bed_size() const;
  // Runs one operating point on an engine that holds the settled bed (make_engine(point.gap_mm) with
  // the settled checkpoint loaded). Throws std::invalid_argument naming a field out of range.
  FeederResult run(Engine& engine, const FeederPoint& point, const FeederHooks& hooks = {}) const;

  // Everything that shapes the settled bed, as text: two cases with the same key share one cached
  // bed. The thread count is not in it: a bed settled on one thread count serves every other (it
  // differs from the one they would settle in the last bits only).
  std::string settled_bed_key() const;

  // The geometry for export (STL) and for other DEM codes, in the feeder frame, metres. The funnel:
  // inner wall, the annular bottom face at the outlet and the outer wall up to kOuterWallHeight_mm.
  TriangleMesh screw_mesh() const;
  TriangleMesh funnel_mesh() const;
  static constexpr double kOuterWallHeight_mm = 8.0;  // powder outside never heaps higher

  // Cell I of Fig. 5(b) at this gap: 18 mm across, the 4 mm under the screw's bottom end (down to the
  // base when the screw sits lower). In the contracting outlet the 18 mm disc would reach outside the
  // cone, so its equivalent keeps the straight funnel's 1 mm clearance to the wall at the outlet:
  // diameter contracting_outlet_diameter_mm - (D_i - 18 mm).
  CylinderRegion cell_1(double gap_mm) const;
  // Cell II: 18 mm across, 8 mm high from the screw's bottom end (its last pitch).
  CylinderRegion cell_2() const;
  // The part of cell II the screw (shaft and blade) does not fill, m^3.
  double cell_2_free_volume_m3() const;

  // Where a particle of this case may be in a make_engine(gap_mm) engine, m: what run() keeps (up to
  // kStrayRadiusFactor funnel outer radii from the axis, kBelowBase_m under the base) up to the top of
  // the funnel (the feed zone and its headroom above the fill level) and a particle above it.
  struct Box {
    Vec3 min_m, max_m;
  };
  Box particle_domain(double gap_mm) const;
  static constexpr double kStrayRadiusFactor = 5.0;
  static constexpr double kBelowBase_m = 5e-3;

  // Indices of the walls in make_engine()'s engines.
  static constexpr std::size_t kBaseWall = 0, kFunnelWall = 1, kScrewWall = 2;

 private:
  bool inside_solid(const Vec3& centre_m, double radius_m) const;  // overlaps the screw or is outside the funnel
  double funnel_radius_m(double z_m) const;
  double funnel_outer_radius_m() const;

  FeederRig rig_;
  FeederPowder powder_;
  FeederSettings settings_;
  SizeDistribution sizes_;
};

}  // namespace afsd::dem
