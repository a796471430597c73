// Fitting the critical flow ratio RF_crit from labelled jam observations (paper section 3.1.3,
// Fig. 14): the threshold on RF that best separates jammed from free points, with the confidence the
// paper reports (share of points on the right side) and the points on the wrong side.
#pragma once

#include <cstddef>
#include <vector>

#include "models/feeder/feeder_model.hpp"

namespace afsd::feeder {

struct JamObservation {
  OperatingPoint point;
  bool jammed = false;
};

struct ClassifiedObservation {
  std::size_t index = 0;  // position in the input
  double rf = 0.0;
  bool jammed = false;
};

struct RfCritFit {
  double rf_crit = 0.0;   // jam predicted when RF > rf_crit
  double rf_lower = 0.0;  // every threshold in [rf_lower, rf_upper) classifies equally well
  double rf_upper = 0.0;
  double confidence = 0.0;  // share of observations on the right side, 0..1
  std::size_t total = 0;
  std::vector<ClassifiedObservation> misclassified;
};

// Sweeps every threshold between consecutive distinct RF values and keeps the one with the fewest
// misclassified points; among equally good thresholds the widest interval wins and its geometric
// midpoint is returned (RF spans decades, so the midpoint is taken in log space). The model supplies
// RF for each point (its geometry and particle size); its own rf_crit is not used.
// Requires at least one observation.
RfCritFit fit_rf_crit(const FeederModel& model, const std::vector<JamObservation>& observations);

}  // namespace afsd::feeder
