#include "models/feeder/calibration.hpp"

#include "models/feeder/rf_fit.hpp"

namespace afsd::feeder {

Calibration calibrate(const FeederModel& model, const std::vector<CalibrationPoint>& points) {
  std::vector<MfrObservation> flows;
  std::vector<JamObservation> verdicts;
  std::size_t jammed = 0;
  for (const CalibrationPoint& p : points) {
    verdicts.push_back({p.point, p.jammed});
    if (p.jammed) {
      ++jammed;
    } else {
      flows.push_back({p.point, p.mfr_g_s});
    }
  }
  Calibration c;
  c.mfr = fit_mfr_coefficients(model, flows);
  if (jammed > 0 && jammed < verdicts.size()) c.rf_crit = fit_rf_crit(model, verdicts).rf_crit;
  return c;
}

}  // namespace afsd::feeder
