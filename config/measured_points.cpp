#include "config/measured_points.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "models/yaml/yaml_reader.hpp"

namespace afsd::config {

namespace {

constexpr int kFields = 5;

double parse_number(const std::string& text, const std::string& file, int line, const char* field, const Range& range) {
  double v = 0.0;
  if (!parse_number_text(text, v)) throw ConfigError(file, line, field, "'" + text + "' is not a number; " + range.describe());
  if (!range.contains(v)) throw ConfigError(file, line, field, text + " is out of range; " + range.describe());
  return v;
}

bool parse_jammed(const std::string& text, const std::string& file, int line) {
  if (text == "1" || text == "true" || text == "yes") return true;
  if (text == "0" || text == "false" || text == "no") return false;
  throw ConfigError(file, line, "jammed", "'" + text + "' must be 1/0, true/false or yes/no");
}

void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

}  // namespace

std::vector<MeasuredPoint> load_measured_points(const std::filesystem::path& path, double particle_size_mm) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw ConfigError(file, 0, "", "cannot open the measured points file");
  std::string line;
  if (!std::getline(in, line)) throw ConfigError(file, 1, "", std::string("empty file; expected the header ") + kMeasuredPointsHeader);
  strip_cr(line);
  if (line != kMeasuredPointsHeader) {
    throw ConfigError(file, 1, "", "header '" + line + "' must be " + kMeasuredPointsHeader);
  }
  const Range u_range{0.0, 1000.0, "mm/s"};
  const Range omega_range{0.0, 3000.0, "rpm"};
  const Range gap_range{particle_size_mm, 50.0, "mm (above the powder's d50_mm)", true};
  const Range mfr_range{0.0, 1e4, "g/s"};
  std::vector<MeasuredPoint> points;
  for (int number = 2; std::getline(in, line); ++number) {
    strip_cr(line);
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string f; std::getline(split, f, ',');) fields.push_back(f);
    if (line.back() == ',') fields.emplace_back();
    if (static_cast<int>(fields.size()) != kFields) {
      throw ConfigError(file, number, "", "expected " + std::to_string(kFields) + " fields " + kMeasuredPointsHeader +
                                              ", got " + std::to_string(fields.size()));
    }
    MeasuredPoint p;
    p.point.u_mm_s = parse_number(fields[0], file, number, "u_mm_s", u_range);
    p.point.omega_rpm = parse_number(fields[1], file, number, "omega_rpm", omega_range);
    p.point.gap_mm = parse_number(fields[2], file, number, "gap_mm", gap_range);
    p.mfr_g_s = parse_number(fields[3], file, number, "mfr_g_s", mfr_range);
    p.jammed = parse_jammed(fields[4], file, number);
    points.push_back(p);
  }
  return points;
}

}  // namespace afsd::config
