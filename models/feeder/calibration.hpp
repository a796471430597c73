// The model calibration from observed operating points (DESIGN.md section 6; issue: "refits the
// reduced-order model's coefficients"): the two MFR branch coefficients fitted to the points that
// flowed (mfr_fit.hpp), and RF_crit to the jam verdicts (rf_fit.hpp) when there are both jammed and
// free points. One function, used by the daemon's DEM thread (DEM results and measured points) and
// by `afsd-model calibrate` (a measured-points file). Pure, no I/O.
#pragma once

#include <optional>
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
  std::optional<double> rf_crit;  // from the verdicts, when jammed and free points are both there
};

Calibration calibrate(const FeederModel& model, const std::vector<CalibrationPoint>& points);

}  // namespace afsd::feeder
