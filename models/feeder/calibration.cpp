#include "models/feeder/calibration.hpp"

#include <cstdio>

#include "models/feeder/rf_fit.hpp"

namespace afsd::feeder {

Calibration calibrate(const FeederModel& model, const std::vector<CalibrationPoint>& points,
                      const MfrFitSettings& settings) {
  std::vector<MfrObservation> flows;
  std::vector<JamObservation> verdicts;
  Calibration c;
  for (const CalibrationPoint& p : points) {
    verdicts.push_back({p.point, p.jammed});
    if (p.jammed) {
      ++c.jammed_points;
    } else {
      ++c.free_points;
      flows.push_back({p.point, p.mfr_g_s});
    }
  }
  c.mfr = fit_mfr_coefficients(model, flows, settings);
  if (c.jammed_points > 0 && c.free_points > 0) c.rf_crit = fit_rf_crit(model, verdicts).rf_crit;
  return c;
}

std::string describe_rf_crit(const Calibration& c) {
  char text[96];
  if (c.rf_crit) {
    std::snprintf(text, sizeof text, "%.4g (from %zu jammed and %zu free points)", *c.rf_crit, c.jammed_points,
                  c.free_points);
  } else {
    std::snprintf(text, sizeof text, "none (needs jammed and free points: %zu jammed, %zu free)", c.jammed_points,
                  c.free_points);
  }
  return text;
}

std::string describe(const Calibration& c) {
  const std::size_t needed = c.mfr.min_points_per_branch;
  return "phi_gap " + describe(c.mfr.phi_gap, needed) + "; phi_screw_eta " + describe(c.mfr.phi_screw_eta, needed) +
         "; RF_crit " + describe_rf_crit(c);
}

}  // namespace afsd::feeder
