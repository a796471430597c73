// Measured operating points for the model calibration (dem.measured_points_file): a CSV file with
// the header u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed and one point per row, measured on the rig with
// the config's powder. Loading validates every row; a bad one is a ConfigError naming FILE:LINE and
// the field, with the allowed range, like the YAML config's errors.
#pragma once

#include <filesystem>
#include <vector>

#include "models/feeder/calibration.hpp"

namespace afsd::config {

// A row of the file is a calibration point as the model takes it (`jammed` read as 1/0,
// true/false or yes/no).
using MeasuredPoint = feeder::CalibrationPoint;

inline constexpr const char* kMeasuredPointsHeader = "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed";

// Throws ConfigError for a missing file, a wrong header, a row with the wrong number of fields, a
// field that is not a number in its range (u_mm_s [0, 1000] mm/s, omega_rpm [0, 3000] rpm, gap_mm
// above particle_size_mm and at most 50 mm, mfr_g_s [0, 1e4] g/s) or a jammed that is not a boolean.
// Blank lines are skipped; a file with a header and no rows gives no points.
std::vector<MeasuredPoint> load_measured_points(const std::filesystem::path& file, double particle_size_mm);

}  // namespace afsd::config
