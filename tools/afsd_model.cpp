// afsd-model: the reduced-order feeder model at the command line (jam check, operating window,
// inversion of a target mass flow, RF_crit fit from labelled observations, calibration of the MFR
// coefficients from measured points as the daemon's DEM thread does it, and the model as pictures:
// the operating map and the MFR curves, drawn by tools/plot/feeder_figures.hpp).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/csv_table.hpp"
#include "config/feeder_config.hpp"
#include "config/measured_points.hpp"
#include "models/feeder/calibration.hpp"
#include "models/feeder/feeder_model.hpp"
#include "models/feeder/rf_fit.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tools/plot/feeder_figures.hpp"
#include "tools/plot/placement_json.hpp"

namespace {

using afsd::config::FeederConfig;
using afsd::config::PowderConfig;
using afsd::feeder::FeederModel;
using afsd::feeder::OperatingPoint;

// A bad argument: reported as one line naming it, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string config_path = afsd::config::default_config_path().string();
  std::string powder;
  std::optional<double> gap_mm;
  double u_mm_s = 0.0;
  double omega_rpm = 0.0;
  double mfr_g_s = 0.0;
  std::string csv_path;
  bool json = false;
  std::vector<double> u_list_mm_s;  // curves: one curve per U
  std::string out_path;
  int width_px = 900;
  int height_px = 600;
};

std::string fmt(double v, int precision = 4) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream out;
  out.precision(precision);
  out << v;
  return out.str();
}

// JSON has no infinity; a non-finite value (RF with nothing taken away) is written as null.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void require_non_negative(const char* name, double v) {
  if (!std::isfinite(v) || v < 0.0) throw UsageError(std::string(name) + ": " + fmt(v) + " must be >= 0");
}

struct Setup {
  FeederConfig config;
  PowderConfig powder;
  double gap_mm;
  FeederModel model() const { return {config.geometry, powder.physics, powder.mfr}; }
};

Setup load(const Options& opt) {
  Setup s{afsd::config::load_feeder_config(opt.config_path), {}, 0.0};
  if (!opt.powder.empty()) {
    try {
      s.config = afsd::config::with_powder(std::move(s.config), opt.powder);
    } catch (const afsd::config::ConfigError& e) {
      throw UsageError("--powder: powder '" + opt.powder + "' does not load: " + e.what());
    }
  }
  s.powder = s.config.powder;
  s.gap_mm = opt.gap_mm.value_or(s.config.gap_mm);
  if (!std::isfinite(s.gap_mm) || s.gap_mm <= s.powder.physics.particle_size_mm) {
    throw UsageError("--gap-mm: " + fmt(s.gap_mm) + " mm must exceed the particle size d50 " +
                     fmt(s.powder.physics.particle_size_mm) + " mm of powder " + s.powder.name);
  }
  return s;
}

int run_jam(const Options& opt) {
  require_non_negative("--u-mm-s", opt.u_mm_s);
  require_non_negative("--omega-rpm", opt.omega_rpm);
  const Setup s = load(opt);
  const auto e = s.model().evaluate({opt.u_mm_s, opt.omega_rpm, s.gap_mm});
  if (opt.json) {
    nlohmann::json j{{"rf", number(e.rf)},
                     {"rf_crit", e.rf_crit},
                     {"omega_jam_rpm", e.omega_jam_rpm},
                     {"omega_knee_rpm", e.omega_knee_rpm},
                     {"mfr_g_s", e.mfr_g_s},
                     {"nmfr_mm_s", e.nmfr_mm_s},
                     {"jammed", e.jammed}};
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "powder " << s.powder.name << " (" << s.powder.material << "), gap " << fmt(s.gap_mm) << " mm, U "
            << fmt(opt.u_mm_s) << " mm/s, omega " << fmt(opt.omega_rpm) << " rpm\n"
            << "  RF        " << fmt(e.rf) << "  (RF_crit " << fmt(e.rf_crit) << ")\n"
            << "  omega_jam " << fmt(e.omega_jam_rpm) << " rpm\n"
            << "  omega_c   " << fmt(e.omega_knee_rpm) << " rpm (knee: flat below, linear above)\n"
            << "  MFR       " << fmt(e.mfr_g_s) << " g/s\n"
            << "  NMFR      " << fmt(e.nmfr_mm_s) << " mm/s\n"
            << "  verdict   " << (e.jammed ? "JAMMED" : "free") << ", margin " << fmt(100.0 * e.margin, 3)
            << " % of the boundary\n";
  return 0;
}

int run_window(const Options& opt) {
  require_non_negative("--u-mm-s", opt.u_mm_s);
  const Setup s = load(opt);
  const FeederModel model = s.model();
  const double margin = s.config.control.jam_margin_fraction;
  const double omega_jam = model.omega_jam_rpm(opt.u_mm_s, s.gap_mm);
  const double omega_knee = model.omega_knee_rpm(opt.u_mm_s, s.gap_mm);
  const double omega_high = std::min((1.0 - margin) * omega_jam, s.config.control.omega_max_rpm);
  const bool open = omega_high > omega_knee;
  const double mfr_low = model.mfr_g_s({opt.u_mm_s, omega_knee, s.gap_mm});
  const double mfr_high = model.mfr_g_s({opt.u_mm_s, omega_high, s.gap_mm});
  if (opt.json) {
    nlohmann::json j{{"powder", s.powder.name},
                     {"gap_mm", s.gap_mm},
                     {"u_mm_s", opt.u_mm_s},
                     {"jam_margin_fraction", margin},
                     {"omega_jam_rpm", omega_jam},
                     {"omega_knee_rpm", omega_knee},
                     {"omega_min_rpm", omega_knee},
                     {"omega_max_rpm", omega_high},
                     {"mfr_min_g_s", mfr_low},
                     {"mfr_max_g_s", mfr_high},
                     {"open", open}};
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "powder " << s.powder.name << ", gap " << fmt(s.gap_mm) << " mm, U " << fmt(opt.u_mm_s)
            << " mm/s, jam margin " << fmt(100.0 * margin, 3) << " %\n"
            << "  jam speed omega_jam  " << fmt(omega_jam) << " rpm\n"
            << "  knee omega_c         " << fmt(omega_knee) << " rpm\n";
  if (open) {
    std::cout << "  usable omega         " << fmt(omega_knee) << " .. " << fmt(omega_high) << " rpm\n"
              << "  MFR over that range  " << fmt(mfr_low) << " .. " << fmt(mfr_high) << " g/s\n";
  } else {
    std::cout << "  no linear window: the limit " << fmt(omega_high) << " rpm is below the knee; raise U or the gap\n";
  }
  return 0;
}

int run_invert(const Options& opt) {
  require_non_negative("--u-mm-s", opt.u_mm_s);
  require_non_negative("--mfr-g-s", opt.mfr_g_s);
  const Setup s = load(opt);
  const FeederModel model = s.model();
  const double margin = s.config.control.jam_margin_fraction;
  const double omega_limit =
      std::min((1.0 - margin) * model.omega_jam_rpm(opt.u_mm_s, s.gap_mm), s.config.control.omega_max_rpm);
  const auto inv = model.invert(opt.mfr_g_s, opt.u_mm_s, s.gap_mm, omega_limit);
  const bool ok = inv.status == afsd::feeder::InversionStatus::kOk;
  if (opt.json) {
    nlohmann::json j{{"status", afsd::feeder::to_string(inv.status)},
                     {"omega_rpm", ok ? nlohmann::json(inv.omega_rpm) : nlohmann::json(nullptr)},
                     {"omega_limit_rpm", omega_limit},
                     {"mfr_min_g_s", inv.mfr_min_g_s},
                     {"mfr_max_g_s", inv.mfr_max_g_s}};
    std::cout << j.dump() << "\n";
  } else if (ok) {
    std::cout << "command omega " << fmt(inv.omega_rpm) << " rpm for " << fmt(opt.mfr_g_s) << " g/s (powder "
              << s.powder.name << ", gap " << fmt(s.gap_mm) << " mm, U " << fmt(opt.u_mm_s) << " mm/s)\n";
  } else {
    std::cout << fmt(opt.mfr_g_s) << " g/s: " << afsd::feeder::to_string(inv.status) << "; reachable "
              << fmt(inv.mfr_min_g_s) << " .. " << fmt(inv.mfr_max_g_s) << " g/s at U " << fmt(opt.u_mm_s)
              << " mm/s (omega limit " << fmt(omega_limit) << " rpm)\n";
  }
  return ok ? 0 : 3;
}

// A CSV file's error (FILE:LINE: column: problem) after the option that named the file.
template <typename Load>
auto named_by_option(const char* option, Load load) {
  try {
    return load();
  } catch (const afsd::config::ConfigError& e) {
    throw UsageError(std::string(option) + ": " + e.what());
  }
}

int run_fit(const Options& opt) {
  Options with_gap = opt;
  const Setup s = load(with_gap);
  const auto rows = named_by_option(
      "--csv", [&] { return afsd::config::load_jam_observations(opt.csv_path, s.powder.physics.particle_size_mm); });
  if (rows.empty()) throw UsageError("--csv: " + opt.csv_path + ": no observations after the header");
  const auto fit = afsd::feeder::fit_rf_crit(s.model(), rows);
  if (opt.json) {
    nlohmann::json miss = nlohmann::json::array();
    for (const auto& m : fit.misclassified) {
      const auto& p = rows[m.index].point;
      miss.push_back({{"row", m.index + 2},
                      {"u_mm_s", p.u_mm_s},
                      {"omega_rpm", p.omega_rpm},
                      {"gap_mm", p.gap_mm},
                      {"jammed", m.jammed},
                      {"rf", number(m.rf)}});
    }
    nlohmann::json j{{"powder", s.powder.name},
                     {"rf_crit", fit.rf_crit},
                     {"rf_crit_lower", fit.rf_lower},
                     {"rf_crit_upper", number(fit.rf_upper)},
                     {"confidence_percent", 100.0 * fit.confidence},
                     {"points", fit.total},
                     {"misclassified", miss}};
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "RF_crit " << fmt(fit.rf_crit) << " (any value in " << fmt(fit.rf_lower) << " .. " << fmt(fit.rf_upper)
            << " separates equally well)\n"
            << "confidence " << fmt(100.0 * fit.confidence, 3) << " % (" << fit.total - fit.misclassified.size()
            << " of " << fit.total << " points on the right side)\n";
  for (const auto& m : fit.misclassified) {
    const auto& p = rows[m.index].point;
    std::cout << "  wrong side: row " << m.index + 2 << " U " << fmt(p.u_mm_s) << " mm/s, omega " << fmt(p.omega_rpm)
              << " rpm, gap " << fmt(p.gap_mm) << " mm, RF " << fmt(m.rf) << ", observed "
              << (m.jammed ? "jammed" : "free") << "\n";
  }
  return 0;
}

// The daemon's calibration (models/feeder/calibration.hpp, with the config's
// dem.calibration_min_points_per_branch) on a measured-points file alone, and where the knee and the
// jam boundary move for each (U, gap) of the file.
int run_calibrate(const Options& opt) {
  const Setup s = load(opt);
  const auto points = named_by_option(
      "--points", [&] { return afsd::config::load_measured_points(opt.csv_path, s.powder.physics.particle_size_mm); });
  if (points.empty()) throw UsageError("--points: " + opt.csv_path + ": no points after the header");
  const FeederModel shipped = s.model();
  const std::size_t min_points = s.config.dem.calibration_min_points_per_branch;
  const afsd::feeder::Calibration calibration = afsd::feeder::calibrate(shipped, points, {min_points});
  const afsd::feeder::MfrFit& fit = calibration.mfr;
  const std::optional<double>& rf_crit = calibration.rf_crit;
  afsd::feeder::PowderPhysics physics = s.powder.physics;
  if (rf_crit) physics.rf_crit = *rf_crit;
  const FeederModel fitted(s.config.geometry, physics, fit.coefficients);

  std::vector<std::pair<double, double>> u_gaps;  // distinct (U, gap), in file order
  for (const auto& m : points) {
    const std::pair<double, double> key{m.point.u_mm_s, m.point.gap_mm};
    if (std::find(u_gaps.begin(), u_gaps.end(), key) == u_gaps.end()) u_gaps.push_back(key);
  }
  if (opt.json) {
    nlohmann::json knees = nlohmann::json::array();
    for (const auto& [u, gap] : u_gaps) {
      knees.push_back({{"u_mm_s", u},
                       {"gap_mm", gap},
                       {"omega_knee_rpm", number(fitted.omega_knee_rpm(u, gap))},
                       {"omega_knee_rpm_before", number(shipped.omega_knee_rpm(u, gap))},
                       {"omega_jam_rpm", number(fitted.omega_jam_rpm(u, gap))}});
    }
    nlohmann::json j{{"powder", s.powder.name},
                     {"points", points.size()},
                     {"used_points", fit.used_points},
                     {"min_points_per_branch", min_points},
                     {"gap_side_points", fit.gap_side_points},
                     {"screw_side_points", fit.screw_side_points},
                     {"rms_residual_g_s", fit.rms_residual_g_s},
                     {"rf_crit", rf_crit ? nlohmann::json(*rf_crit) : nlohmann::json(nullptr)},
                     {"rf_crit_before", s.powder.physics.rf_crit},
                     {"jammed_points", calibration.jammed_points},
                     {"free_points", calibration.free_points},
                     {"knees", knees}};
    // Per coefficient: the value after, before, whether fitted, the verdict, the points on its branch,
    // the least-squares value judged and its standard error (null when there is none).
    auto coefficient = [&](const std::string& name, const afsd::feeder::CoefficientFit& c) {
      j[name] = c.value;
      j[name + "_before"] = c.present;
      j[name + "_fitted"] = c.fitted();
      j[name + "_verdict"] = afsd::feeder::to_string(c.verdict);
      j[name + "_points"] = c.branch_points;
      j[name + "_proposed"] = number(c.proposed);
      j[name + "_std_error"] = number(c.std_error);
    };
    coefficient("phi_gap", fit.phi_gap);
    coefficient("phi_screw_eta", fit.phi_screw_eta);
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "powder " << s.powder.name << ", " << points.size() << " points from " << opt.csv_path << " ("
            << fit.used_points << " used for the MFR fit, rms " << fmt(fit.rms_residual_g_s, 3)
            << " g/s; a coefficient needs " << min_points << " points on its branch)\n";
  std::cout << "  phi_gap       " << afsd::feeder::describe(fit.phi_gap, min_points) << "\n";
  std::cout << "  phi_screw_eta " << afsd::feeder::describe(fit.phi_screw_eta, min_points) << "\n";
  std::cout << "  RF_crit       " << fmt(s.powder.physics.rf_crit)
            << (rf_crit ? " -> " : " kept, from the powder file; fitted: ")
            << afsd::feeder::describe_rf_crit(calibration) << "\n";
  for (const auto& [u, gap] : u_gaps) {
    std::cout << "  U " << fmt(u) << " mm/s, gap " << fmt(gap) << " mm: knee " << fmt(shipped.omega_knee_rpm(u, gap))
              << " -> " << fmt(fitted.omega_knee_rpm(u, gap)) << " rpm, jam boundary "
              << fmt(fitted.omega_jam_rpm(u, gap)) << " rpm\n";
  }
  return 0;
}

// ---- the figures ---------------------------------------------------------------------------------

using afsd::plot::ObservedPoint;

// The picture's format from --out's extension, checked before any work so a bad name writes nothing.
afsd::plot::Format out_format(const Options& opt) {
  if (const auto f = afsd::plot::format_of(opt.out_path)) return *f;
  throw UsageError("--out: " + opt.out_path + ": the format comes from the extension, one of .png, .svg, .pdf");
}

// The points of a --points file split by the figure's gap: those within kSameGapToleranceMm of it are
// drawn, the rest are only counted.
struct FigurePoints {
  std::vector<ObservedPoint> at_gap;
  std::size_t other_gap = 0;
};

// A measured-points file (calibrate; the DEM sweep's points) or a jam observations file (fit; the DEM
// sweep's jam file), told apart by the header and read by its own validating reader.
FigurePoints load_figure_points(const std::string& path, const Setup& s) {
  FigurePoints out;
  if (path.empty()) return out;
  const double d50_mm = s.powder.physics.particle_size_mm;
  auto keep = [&](const OperatingPoint& p, std::optional<double> mfr_g_s, bool jammed) {
    if (std::abs(p.gap_mm - s.gap_mm) <= afsd::plot::kSameGapToleranceMm) {
      out.at_gap.push_back({p.u_mm_s, p.omega_rpm, mfr_g_s, jammed});
    } else {
      ++out.other_gap;
    }
  };
  named_by_option("--points", [&] {
    const auto table = afsd::config::CsvTable::read(path, "points file");
    std::string header;
    for (const auto& h : table.header()) header += (header.empty() ? "" : ",") + h;
    if (header == afsd::config::kMeasuredPointsHeader) {
      for (const auto& m : afsd::config::load_measured_points(path, d50_mm)) keep(m.point, m.mfr_g_s, m.jammed);
    } else if (header == afsd::config::kJamObservationsHeader) {
      for (const auto& o : afsd::config::load_jam_observations(path, d50_mm)) keep(o.point, std::nullopt, o.jammed);
    } else {
      throw UsageError("--points: " + path + ": header '" + header + "' is neither " +
                       afsd::config::kMeasuredPointsHeader + " (measured points) nor " +
                       afsd::config::kJamObservationsHeader + " (jam observations)");
    }
  });
  return out;
}

afsd::plot::FigureInput figure_input(const Options& opt, const Setup& s, std::vector<ObservedPoint> points) {
  const auto& c = s.config.control;
  return {.model = s.model(),
          .powder_name = s.powder.name,
          .gap_mm = s.gap_mm,
          .limits = {c.jam_margin_fraction, c.omega_max_rpm, c.u_max_mm_s},
          .points = std::move(points),
          .width_px = opt.width_px,
          .height_px = opt.height_px};
}

void write_figure(const Options& opt, afsd::plot::Format format, const std::function<void(cairo_t*)>& draw) {
  try {
    afsd::plot::write_picture(opt.out_path, format, opt.width_px, opt.height_px, draw);
  } catch (const afsd::plot::WriteError& e) {
    throw UsageError(std::string("--out: ") + e.what());
  }
}

// What --json says of every figure: the file, and where values lie in it (tools/plot/feeder_figures.hpp).
nlohmann::json placement_json(const Options& opt, const Setup& s, const afsd::plot::Placement& p) {
  nlohmann::json j = afsd::plot::placement_json(p);
  j["out"] = opt.out_path;
  j["width_px"] = opt.width_px;
  j["height_px"] = opt.height_px;
  j["powder"] = s.powder.name;
  j["gap_mm"] = s.gap_mm;
  j["rf_crit"] = s.powder.physics.rf_crit;
  return j;
}

int run_map(const Options& opt) {
  const auto format = out_format(opt);
  const Setup s = load(opt);
  FigurePoints points = load_figure_points(opt.csv_path, s);
  const std::size_t drawn = points.at_gap.size();
  const afsd::plot::OperatingMap map(figure_input(opt, s, std::move(points.at_gap)));
  write_figure(opt, format, [&](cairo_t* cr) { map.draw(cr); });
  if (opt.json) {
    nlohmann::json j = placement_json(opt, s, map.placement());
    j["jam_margin_fraction"] = s.config.control.jam_margin_fraction;
    j["omega_max_rpm"] = s.config.control.omega_max_rpm;
    j["u_max_mm_s"] = s.config.control.u_max_mm_s;
    j["mfr_contours_g_s"] = map.mfr_levels_g_s();
    j["points"] = drawn;
    j["points_wrong_side"] = map.wrong_side_points();
    j["points_other_gap"] = points.other_gap;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "wrote " << opt.out_path << ": operating map of powder " << s.powder.name << " at gap " << fmt(s.gap_mm)
            << " mm (RF_crit " << fmt(s.powder.physics.rf_crit) << ", jam margin "
            << fmt(100.0 * s.config.control.jam_margin_fraction, 3) << " %)";
  if (!opt.csv_path.empty()) {
    std::cout << "; points drawn " << drawn << ", on the wrong side of the boundary " << map.wrong_side_points()
              << ", at other gaps (not drawn) " << points.other_gap;
  }
  std::cout << "\n";
  return 0;
}

int run_curves(const Options& opt) {
  const auto format = out_format(opt);
  for (const double u : opt.u_list_mm_s) {
    if (!std::isfinite(u) || u <= 0.0 || u > 1000.0) {
      throw UsageError("--u-mm-s: " + fmt(u) + " mm/s must be > 0 and at most 1000");
    }
  }
  const Setup s = load(opt);
  FigurePoints points = load_figure_points(opt.csv_path, s);
  std::vector<double> u_list = opt.u_list_mm_s;
  if (u_list.empty()) {  // one curve per U of the points that carry an MFR, in file order
    for (const auto& p : points.at_gap) {
      const bool known = std::any_of(u_list.begin(), u_list.end(), [&](double u) {
        return std::abs(u - p.u_mm_s) <= afsd::plot::kSameUToleranceMmS;
      });
      if (p.mfr_g_s && p.u_mm_s > 0.0 && !known) u_list.push_back(p.u_mm_s);
    }
  }
  if (u_list.empty()) {
    throw UsageError(
        "--u-mm-s: no traverse speed to draw: give --u-mm-s U[,U...] (mm/s, > 0 and at most 1000), or "
        "--points with MFR values at gap " +
        fmt(s.gap_mm) + " mm");
  }
  const std::size_t in_file = points.at_gap.size() + points.other_gap;
  const afsd::plot::MfrCurves curves(figure_input(opt, s, std::move(points.at_gap)), u_list);
  write_figure(opt, format, [&](cairo_t* cr) { curves.draw(cr); });
  const std::size_t drawn = curves.drawn_points();
  if (opt.json) {
    nlohmann::json j = placement_json(opt, s, curves.placement());
    nlohmann::json list = nlohmann::json::array();
    for (const auto& c : curves.curves()) {
      list.push_back({{"u_mm_s", c.u_mm_s},
                      {"omega_knee_rpm", c.omega_knee_rpm},
                      {"mfr_knee_g_s", c.mfr_knee_g_s},
                      {"omega_jam_rpm", c.omega_jam_rpm},
                      {"mfr_jam_g_s", c.mfr_jam_g_s}});
    }
    j["curves"] = list;
    j["omega_max_rpm"] = s.config.control.omega_max_rpm;
    j["points"] = drawn;
    j["points_not_drawn"] = in_file - drawn;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "wrote " << opt.out_path << ": MFR against omega for powder " << s.powder.name << " at gap "
            << fmt(s.gap_mm) << " mm\n";
  for (const auto& c : curves.curves()) {
    std::cout << "  U " << fmt(c.u_mm_s) << " mm/s: knee " << fmt(c.omega_knee_rpm) << " rpm (" << fmt(c.mfr_knee_g_s)
              << " g/s), jam speed " << fmt(c.omega_jam_rpm) << " rpm (" << fmt(c.mfr_jam_g_s) << " g/s)\n";
  }
  if (!opt.csv_path.empty()) {
    std::cout << "  " << drawn << " of " << in_file
              << " points drawn (the others are at another gap, another U or carry no MFR)\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "afsd-model: the reduced-order screw feeder model (jam boundary, MFR, inversion, RF_crit fit, calibration, "
      "operating map and MFR curves)"};
  app.require_subcommand(1);
  // Options of the app itself are taken before or after the subcommand (set before adding them).
  app.fallthrough();
  Options opt;
  app.add_option("--config", opt.config_path, "feeder config YAML")->capture_default_str();
  app.add_flag("--json", opt.json, "print one JSON object instead of text");

  auto add_common = [&](CLI::App* sub, bool with_gap = true) {
    sub->add_option("--powder", opt.powder, "powder name (A, B, C) or path to a powder YAML; default: the config's");
    if (with_gap)
      sub->add_option("--gap-mm", opt.gap_mm, "gap between funnel outlet and base, mm; default: the config's");
  };
  CLI::App* jam = app.add_subcommand("jam", "RF, RF_crit, jam speed, knee, MFR and verdict at one operating point");
  add_common(jam);
  jam->add_option("--u-mm-s", opt.u_mm_s, "traverse speed U, mm/s")->required();
  jam->add_option("--omega-rpm", opt.omega_rpm, "screw speed, rpm")->required();
  CLI::App* window = app.add_subcommand("window", "usable screw speed range (knee to jam margin) and its MFR range");
  add_common(window);
  window->add_option("--u-mm-s", opt.u_mm_s, "traverse speed U, mm/s")->required();
  CLI::App* invert = app.add_subcommand("invert", "screw speed that delivers a target mass flow rate");
  add_common(invert);
  invert->add_option("--u-mm-s", opt.u_mm_s, "traverse speed U, mm/s")->required();
  invert->add_option("--mfr-g-s", opt.mfr_g_s, "target mass flow rate, g/s")->required();
  CLI::App* fit =
      app.add_subcommand("fit", "fit RF_crit to labelled observations (CSV u_mm_s,omega_rpm,gap_mm,jammed)");
  add_common(fit);
  fit->add_option("--csv", opt.csv_path, "observations CSV")->required();
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "refit phi_gap, phi_screw_eta (and RF_crit) to measured points, as the daemon's calibration does");
  add_common(calibrate, false);  // no --gap-mm: every point carries its own gap
  calibrate->add_option("--points", opt.csv_path, "measured points CSV (u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed)")
      ->required();

  auto add_picture = [&](CLI::App* sub) {
    sub->add_option("--out", opt.out_path, "output picture: FILE.png, FILE.svg or FILE.pdf")->required();
    sub->add_option("--width-px", opt.width_px, "picture width, pixels")
        ->capture_default_str()
        ->check(CLI::Range(400, 10000));
    sub->add_option("--height-px", opt.height_px, "picture height, pixels")
        ->capture_default_str()
        ->check(CLI::Range(300, 10000));
  };
  CLI::App* map = app.add_subcommand(
      "map", "picture of the omega-U plane: jam region, margin line, knee, MFR contours, drive limits, points");
  add_common(map);
  add_picture(map);
  map->add_option("--points", opt.csv_path,
                  "points to mark jammed or free: a calibrate (measured points) or fit (jam observations) CSV");
  CLI::App* curves_cmd = app.add_subcommand(
      "curves", "picture of MFR against omega for each U, with the knee and the jam speed, and measured points");
  add_common(curves_cmd);
  add_picture(curves_cmd);
  curves_cmd->add_option("--u-mm-s", opt.u_list_mm_s, "traverse speeds U, mm/s, comma-separated; default: the points'")
      ->delimiter(',');
  curves_cmd->add_option("--points", opt.csv_path, "measured points CSV (u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "afsd-model: " << e.what() << "\n";
    return 2;
  }
  try {
    if (jam->parsed()) return run_jam(opt);
    if (window->parsed()) return run_window(opt);
    if (invert->parsed()) return run_invert(opt);
    if (calibrate->parsed()) return run_calibrate(opt);
    if (map->parsed()) return run_map(opt);
    if (curves_cmd->parsed()) return run_curves(opt);
    return run_fit(opt);
  } catch (const UsageError& e) {
    std::cerr << "afsd-model: " << e.what() << "\n";
    return 2;
  } catch (const afsd::config::ConfigError& e) {
    std::cerr << "afsd-model: " << e.what() << "\n";
    return 2;
  }
}
