#include "config/measured_points.hpp"

#include "config/csv_table.hpp"
#include "models/yaml/yaml_reader.hpp"

namespace afsd::config {

namespace {

// Columns 0..2 of both files: the operating point, in the ranges load_measured_points documents.
feeder::OperatingPoint operating_point(const CsvTable& t, const CsvRow& row, double particle_size_mm) {
  const Range u_range{0.0, 1000.0, "mm/s"};
  const Range omega_range{0.0, 3000.0, "rpm"};
  const Range gap_range{particle_size_mm, 50.0, "mm (above the powder's d50_mm)", true};
  feeder::OperatingPoint p;
  p.u_mm_s = t.number(row, 0, u_range);
  p.omega_rpm = t.number(row, 1, omega_range);
  p.gap_mm = t.number(row, 2, gap_range);
  return p;
}

}  // namespace

std::vector<MeasuredPoint> load_measured_points(const std::filesystem::path& path, double particle_size_mm) {
  const CsvTable t = CsvTable::read(path, "measured points file", kMeasuredPointsHeader);
  const Range mfr_range{0.0, 1e4, "g/s"};
  std::vector<MeasuredPoint> points;
  for (const CsvRow& row : t.rows()) {
    MeasuredPoint p;
    p.point = operating_point(t, row, particle_size_mm);
    p.mfr_g_s = t.number(row, 3, mfr_range);
    p.jammed = t.boolean(row, 4);
    points.push_back(p);
  }
  return points;
}

std::vector<feeder::JamObservation> load_jam_observations(const std::filesystem::path& path, double particle_size_mm) {
  const CsvTable t = CsvTable::read(path, "jam observations file", kJamObservationsHeader);
  std::vector<feeder::JamObservation> observations;
  for (const CsvRow& row : t.rows()) {
    observations.push_back({operating_point(t, row, particle_size_mm), t.boolean(row, 3)});
  }
  return observations;
}

}  // namespace afsd::config
