// The model calibration from observed operating points (docs/dem-feeder-validation.md;
// docs/dem-twin.md, "The daemon's DEM thread"): the two MFR branch coefficients fitted to the points
// that flowed (mfr_fit.hpp: the knee free, a coefficient refitted only from enough points on its
// branch and only when the change exceeds its standard error), and RF_crit to the jam verdicts (rf_fit.hpp) when there
// are both jammed and free points. One function, used by the daemon's DEM thread (DEM results and measured points) and
// by `afsd-model calibrate` (a measured-points file). Pure, no I/O.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "models/feeder/feeder_model.hpp"
#include "models/feeder/mfr_fit.hpp"

namespace afsd::feeder {

// One observed operating point: from a DEM run or measured on the rig.
struct CalibrationPoint {
  OperatingPoint point;
  double mfr_g_s = 0.0;  // delivered; not fitted when jammed
  bool jammed = false;
};

struct Calibration {
  MfrFit mfr;                     // from the free points
  std::optional<double> rf_crit;  // from the verdicts; none unless jammed and free points are both there
  std::size_t jammed_points = 0;
  std::size_t free_points = 0;
};

Calibration calibrate(const FeederModel& model, const std::vector<CalibrationPoint>& points,
                      const MfrFitSettings& settings);

// The calibration in words, one clause per coefficient and RF_crit, as the daemon logs it and
// afsd-model prints it:
//   "phi_gap 0.55 kept (0 points on its branch, 3 needed); phi_screw_eta 0.243 kept (...);
//    RF_crit none (needs jammed and free points: 0 jammed, 1 free)"
std::string describe(const Calibration& c);
// The RF_crit clause alone: the fitted value, or "none (needs jammed and free points: ...)".
std::string describe_rf_crit(const Calibration& c);

}  // namespace afsd::feeder
