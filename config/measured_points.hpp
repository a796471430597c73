// Measured operating points for the model calibration (dem.measured_points_file): a CSV file with
// the header u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed and one point per row, measured on the rig with
// the config's powder; and the jam observations afsd-model fit takes (header
// u_mm_s,omega_rpm,gap_mm,jammed). Both read through config/csv_table.hpp: loading validates every
// row, and a bad one is a ConfigError naming FILE:LINE: the field, with the allowed range.
#pragma once

#include <filesystem>
#include <vector>

#include "models/feeder/calibration.hpp"
#include "models/feeder/rf_fit.hpp"

namespace afsd::config {

// A row of the file is a calibration point as the model takes it (`jammed` a CSV boolean).
using MeasuredPoint = feeder::CalibrationPoint;

inline constexpr const char* kMeasuredPointsHeader = "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed";
inline constexpr const char* kJamObservationsHeader = "u_mm_s,omega_rpm,gap_mm,jammed";

// Throws ConfigError for a missing file, a wrong header, a row with the wrong number of fields, a
// field that is not a number in its range (u_mm_s [0, 1000] mm/s, omega_rpm [0, 3000] rpm, gap_mm
// above particle_size_mm and at most 50 mm, mfr_g_s [0, 1e4] g/s) or a jammed that is not a boolean.
// Blank lines are skipped; a file with a header and no rows gives no points.
std::vector<MeasuredPoint> load_measured_points(const std::filesystem::path& file, double particle_size_mm);

// The same for a jam observations file: the same ranges, no mfr_g_s column.
std::vector<feeder::JamObservation> load_jam_observations(const std::filesystem::path& file, double particle_size_mm);

}  // namespace afsd::config
