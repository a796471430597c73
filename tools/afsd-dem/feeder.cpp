#include "tools/afsd-dem/feeder.hpp"
#include "config/dem_case.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "config/feeder_config.hpp"
#include "models/dem/io/feeder_cache.hpp"
#include "models/dem/io/stl.hpp"
#include "models/dem/io/vtk.hpp"
#include "models/dem/thread_pool.hpp"

namespace afsd::dem::cli {

namespace {

// Half-width of the square the base plane is drawn as in the --pvd series: the deposit's reach.
constexpr double kBaseDrawHalfWidthM = 0.03;

config::FeederConfig load_config(const std::string& path, const std::string& powder, const std::string& outlet) {
  const std::filesystem::path file = path.empty() ? config::default_config_path() : std::filesystem::path(path);
  // The DEM runs any gap, also the ones the daemon refuses (a gap below the particle size is a test).
  config::FeederConfig c = config::load_feeder_config(file);
  if (!powder.empty()) c = config::with_powder(std::move(c), powder);
  if (!outlet.empty()) c.dem.outlet = outlet;
  return c;
}

}  // namespace

int run_feeder(const FeederOptions& o) {
  config::FeederConfig c = load_config(o.config_path, o.powder, o.outlet);
  if (o.duration_s > 0.0) c.dem.duration_s = o.duration_s;
  if (o.transient_s >= 0.0) c.dem.transient_s = o.transient_s;
  if (o.until_steady) c.dem.until_steady = true;
  if (o.fixed_duration) c.dem.until_steady = false;
  if (o.steady_window_s > 0.0) c.dem.steady_window_s = o.steady_window_s;
  if (!o.cache_dir.empty()) c.dem.cache_dir = o.cache_dir;
  c.dem.threads = o.threads > 0 ? o.threads : hardware_threads();
  const FeederCase feeder = afsd::config::feeder_case_from_config(c);
  const std::filesystem::path cache_dir = afsd::config::default_cache_dir(c.dem);

  const bool tty = isatty(STDERR_FILENO) != 0;
  if (tty) std::fprintf(stderr, "settled bed: %s\n", io::settled_bed_path(feeder, cache_dir).c_str());
  io::SettledEngine settled = io::settled_feeder_engine(feeder, o.point.gap_mm, cache_dir);

  FeederHooks hooks;
  int snapshot = 0;
  if (!o.vtk_dir.empty()) {
    std::filesystem::create_directories(o.vtk_dir);
    io::write_mesh_vtk((std::filesystem::path(o.vtk_dir) / "screw.vtk").string(), feeder.screw_mesh());
    io::write_mesh_vtk((std::filesystem::path(o.vtk_dir) / "funnel.vtk").string(), feeder.funnel_mesh());
  }
  std::optional<io::PvdSeries> series;
  if (!o.pvd_dir.empty()) series.emplace(o.pvd_dir, "feeder", kBaseDrawHalfWidthM);
  if (!o.vtk_dir.empty() || series) {
    hooks.snapshot_every_s = o.snapshot_every_s;
    hooks.on_snapshot = [&](const Engine& e, double time_s) {
      if (series) series->write(e, time_s);
      if (o.vtk_dir.empty()) return;
      char name[64];
      std::snprintf(name, sizeof(name), "particles_%05d.vtk", snapshot++);
      io::write_particles_vtk((std::filesystem::path(o.vtk_dir) / name).string(), e);
    };
  }
  std::ofstream csv;
  if (!o.csv.empty()) {
    csv.open(o.csv);
    if (!csv) throw std::runtime_error("--csv: cannot write " + o.csv);
    csv << "time_s,phi_cell1,phi_cell2,base_force_ratio,screw_torque_n_m,delivered_g,loaded_particles,particles\n";
    hooks.on_sample = [&](const FeederSample& s) {
      csv << s.time_s << "," << s.phi_cell1 << "," << s.phi_cell2 << "," << s.base_force_ratio << ","
          << s.screw_torque_n_m << "," << s.delivered_g << "," << s.loaded_particles << "," << s.particles << "\n";
    };
  }
  double last_print_s = -1.0;
  if (tty) {
    hooks.on_progress = [&](double t, double total, double rate) {
      if (t - last_print_s < 0.005 && t < total) return;
      last_print_s = t;
      std::fprintf(stderr, "\rfeeder: t = %.4f s  %5.1f %%  %.3g particle-steps/s   ", t, 100.0 * t / total, rate);
      if (t >= total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }
  const FeederResult r = feeder.run(*settled.engine, o.point, hooks);

  const nlohmann::json out = {{"case", "feeder"},
                              {"powder", feeder.powder().name},
                              {"outlet", c.dem.outlet},
                              {"u_mm_s", o.point.u_mm_s},
                              {"omega_rpm", o.point.omega_rpm},
                              {"gap_mm", o.point.gap_mm},
                              {"duration_s", c.dem.duration_s},
                              {"until_steady", c.dem.until_steady},
                              {"steady_window_s", c.dem.steady_window_s},
                              {"stopped_by", to_string(r.stopped_by)},
                              {"transient_s", r.transient_s},
                              {"averaged_from_s", r.averaged_from_s},
                              {"averaged_to_s", r.averaged_to_s},
                              {"measured_s", r.measured_s},
                              {"mfr_g_s", r.mfr_g_s},
                              {"nmfr_mm_s", r.nmfr_mm_s},
                              {"mfr_eq12_g_s", r.mfr_eq12_g_s},
                              {"outflow_g", r.outflow_g},
                              {"phi_cell1_mean", r.phi_cell1_mean},
                              {"phi_cell1_min", r.phi_cell1_min},
                              {"phi_cell1_max", r.phi_cell1_max},
                              {"cell1_volume_mm3", r.cell1_volume_mm3},
                              {"phi_cell2_mean", r.phi_cell2_mean},
                              {"phi_cell2_min", r.phi_cell2_min},
                              {"phi_cell2_max", r.phi_cell2_max},
                              {"phi_cell2_free_mean", r.phi_cell2_free_mean},
                              {"cell2_volume_mm3", r.cell2_volume_mm3},
                              {"cell2_free_volume_mm3", r.cell2_free_volume_mm3},
                              {"base_force_ratio_mean", r.base_force_ratio_mean},
                              {"base_force_ratio_max", r.base_force_ratio_max},
                              {"base_force_n_mean", r.base_force_n_mean},
                              {"base_force_n_max", r.base_force_n_max},
                              {"bed_weight_n", r.bed_weight_n},
                              {"screw_torque_n_m_mean", r.screw_torque_n_m_mean},
                              {"loaded_particles_mean", r.loaded_particles_mean},
                              {"loaded_particles_max", r.loaded_particles_max},
                              {"loaded_particle_force_n", feeder.settings().loaded_particle_force_n},
                              {"phi_jam", feeder.settings().phi_jam},
                              {"jammed", r.jammed},
                              {"particles", r.particles},
                              {"steps", r.steps},
                              {"dt_s", r.dt_s},
                              {"threads", settled.engine->threads()},
                              {"wall_s", r.wall_s},
                              {"particle_steps_per_s", r.particle_steps_per_s},
                              {"settled_bed", settled.file.string()},
                              {"settled_now", settled.settled_now}};
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    for (const auto& [k, v] : out.items()) std::cout << k << ": " << v << "\n";
  }
  return 0;
}

int export_stl(const ExportOptions& o) {
  const config::FeederConfig c = load_config(o.config_path, "", o.outlet);
  const FeederCase feeder = afsd::config::feeder_case_from_config(c);
  const TriangleMesh mesh = o.part == "screw" ? feeder.screw_mesh() : feeder.funnel_mesh();
  const double scale = o.units == "mm" ? 1e3 : 1.0;
  const std::string out = o.out.empty() ? o.part + ".stl" : o.out;
  // Written beside the target and renamed, so a failed write leaves no half file behind.
  const std::string tmp = out + ".tmp";
  if (o.ascii) {
    io::write_stl_ascii(tmp, mesh, o.part, scale);
  } else {
    io::write_stl_binary(tmp, mesh, scale);
  }
  std::filesystem::rename(tmp, out);
  std::fprintf(stderr, "wrote %s: %zu triangles, %s, feeder frame (z up the screw axis, outlet at z = 0)\n",
               out.c_str(), mesh.triangles.size(), o.units.c_str());
  return 0;
}

}  // namespace afsd::dem::cli
