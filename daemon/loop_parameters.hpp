// Everything the real-time loop needs from the configuration, as one trivially copyable value so a
// reload (SIGHUP) or a model refinement reaches the loop through a wait-free TripleBuffer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "config/feeder_config.hpp"
#include "daemon/control/control_policy.hpp"
#include "daemon/control/jam_supervisor.hpp"
#include "dds/samples.hpp"
#include "models/feeder/feeder_model.hpp"
#include "models/feeder/mfr_fit.hpp"

namespace afsd::daemon {

struct PowderEntry {
  dds::FixedText<32> name;
  feeder::PowderPhysics physics;
  feeder::MfrCoefficients mfr;
};

struct LoopParameters {
  static constexpr std::size_t kMaxPowders = 16;

  std::uint32_t version = 0;  // increases with every new set of parameters
  feeder::ScrewGeometry geometry;
  std::array<PowderEntry, kMaxPowders> powders{};
  std::size_t powder_count = 0;
  std::size_t powder_index = 0;  // the powder in use
  double gap_mm = 3.0;           // delta in use
  control::ControlLimits limits;
  control::JamParameters jam;
  double telemetry_rate_hz = 50.0;
  double health_rate_hz = 2.0;
  double mfr_max_g_s = 1000.0;  // commands above this are typos, not targets

  const PowderEntry& powder() const { return powders[powder_index]; }
  feeder::FeederModel model() const { return {geometry, powder().physics, powder().mfr}; }

  // Index of a powder by name; powder_count when there is none. No allocation.
  std::size_t find_powder(std::string_view name) const {
    for (std::size_t i = 0; i < powder_count; ++i) {
      if (powders[i].name.view() == name) return i;
    }
    return powder_count;
  }
};

// Where a coefficient in use comes from, as afsd/prediction reports it.
struct CoefficientSource {
  bool fitted = false;                       // by a calibration; false: the powder file's value
  std::uint32_t branch_points = 0;           // points on its branch in that fit
  double std_error = feeder::kNotAvailable;  // that fit's standard error; NaN when not fitted
};

// Model coefficients refitted by the DEM thread's calibration (daemon/dem), for one powder. The loop
// applies them to that powder's entry and keeps them across a reload (SIGHUP) of the config.
struct ModelCalibration {
  std::uint32_t version = 0;  // 1, 2, ... per daemon run; 0: no calibration
  dds::FixedText<32> powder_name;
  feeder::MfrCoefficients mfr;
  CoefficientSource phi_gap;
  CoefficientSource phi_screw_eta;
  double rf_crit_dem = feeder::kNotAvailable;  // RF_crit fitted to the DEM's (and measured) jam verdicts;
                                               // NaN: none yet (no jammed and free points both).
                                               // Reported only: the jam margin keeps the powder file's RF_crit.
};

// Builds the loop's parameters from a loaded config: every powder file in the config's powders/
// folder is loaded and validated (a bad one is a ConfigError naming it), and the config's powder is
// the one in use. Boundary code: throws ConfigError.
LoopParameters make_loop_parameters(const config::FeederConfig& config, std::uint32_t version);

}  // namespace afsd::daemon
