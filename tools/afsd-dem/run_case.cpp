#include "tools/afsd-dem/run_case.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

#include "models/dem/io/case_file.hpp"
#include "models/dem/io/checkpoint.hpp"
#include "models/dem/io/stl.hpp"
#include "models/dem/io/vtk.hpp"
#include "tools/afsd-dem/progress.hpp"

namespace afsd::dem::cli {

namespace {

// Half-width of the patch drawn for an unbounded plane or tube in the wall files.
constexpr double kDrawExtentM = 0.05;

std::string numbered(const std::filesystem::path& dir, const std::string& stem, int k, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "_%05d", k);
  return (dir / (stem + buf + ext)).string();
}

}  // namespace

int run_case(const std::string& path, int threads, const PvdOutput& pvd, std::ostream& out) {
  const io::Case c = io::load_case(path);
  auto e = io::build_engine(c, threads);
  if (!c.restart_path.empty()) io::load_checkpoint(*e, c.restart_path);
  const std::filesystem::path dir = c.output_directory;
  if (!c.output_directory.empty()) std::filesystem::create_directories(dir);

  std::ofstream csv;
  if (c.csv_every_s > 0.0 && !dir.empty()) {
    csv.open(dir / "series.csv");
    csv << "time_s,particles,kinetic_energy_j,particle_contacts,mean_coordination";
    for (std::size_t w = 0; w < e->wall_count(); ++w) {
      for (const char* q : {"fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm"})
        csv << "," << e->wall(w).name() << "_" << q;
    }
    for (const auto& p : c.probes) csv << "," << p.name << "_packing_fraction," << p.name << "_particles";
    csv << "\n";
  }
  std::vector<double> probe_sum(c.probes.size(), 0.0);
  int probe_samples = 0;
  int snapshot = 0;
  auto write_vtk = [&] {
    if (c.vtk_every_s <= 0.0 || dir.empty()) return;
    io::write_particles_vtk(numbered(dir, "particles", snapshot, ".vtk"), *e);
    for (std::size_t w = 0; w < e->wall_count(); ++w) {
      io::write_mesh_vtk(numbered(dir, "wall_" + e->wall(w).name(), snapshot, ".vtk"),
                         io::world_mesh(e->wall(w), kDrawExtentM));
    }
    ++snapshot;
  };
  auto write_csv = [&] {
    if (!csv) return;
    csv << e->time_s() << "," << e->size() << "," << e->kinetic_energy_j() << "," << e->particle_contacts() << ","
        << e->mean_coordination();
    for (std::size_t w = 0; w < e->wall_count(); ++w) {
      const Vec3 f = e->wall(w).step_force_n(), t = e->wall(w).step_torque_nm();
      csv << "," << f.x << "," << f.y << "," << f.z << "," << t.x << "," << t.y << "," << t.z;
    }
    for (std::size_t k = 0; k < c.probes.size(); ++k) {
      const RegionProbe p = probe(*e, c.probes[k].region);
      probe_sum[k] += p.packing_fraction;
      csv << "," << p.packing_fraction << "," << p.particles;
    }
    ++probe_samples;
    csv << "\n";
  };
  if (!dir.empty()) {
    for (std::size_t w = 0; w < e->wall_count(); ++w) {
      io::write_stl_binary((dir / ("wall_" + e->wall(w).name() + ".stl")).string(),
                           io::world_mesh(e->wall(w), kDrawExtentM));
    }
  }
  std::optional<io::PvdSeries> series;
  if (!pvd.dir.empty()) series.emplace(pvd.dir, "dem-case", kDrawExtentM);
  write_vtk();
  if (series) series->write(*e, e->time_s());
  const auto steps = static_cast<std::uint64_t>(std::llround(c.duration_s / e->dt_s()));
  // Chunks as long as the finest output interval asks for.
  double every_s = c.duration_s;
  if (c.vtk_every_s > 0.0) every_s = std::min(every_s, c.vtk_every_s);
  if (c.csv_every_s > 0.0) every_s = std::min(every_s, c.csv_every_s);
  if (series) every_s = std::min(every_s, pvd.every_s);
  const auto chunk = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(every_s / e->dt_s())));
  double next_vtk = c.vtk_every_s, next_csv = 0.0, next_pvd = pvd.every_s;
  const double t_start = e->time_s();
  const auto wall_start = std::chrono::steady_clock::now();
  Progress("run").run(*e, steps, chunk, [&] {
    const double t = e->time_s() - t_start;
    if (c.csv_every_s > 0.0 && t + 0.5 * e->dt_s() >= next_csv) {
      write_csv();
      next_csv += c.csv_every_s;
    }
    if (c.vtk_every_s > 0.0 && t + 0.5 * e->dt_s() >= next_vtk) {
      write_vtk();
      next_vtk += c.vtk_every_s;
    }
    if (series && t + 0.5 * e->dt_s() >= next_pvd) {
      series->write(*e, e->time_s());
      next_pvd += pvd.every_s;
    }
  });
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (c.write_checkpoint && !dir.empty()) io::save_checkpoint(*e, (dir / "checkpoint.bin").string());

  nlohmann::json summary = {
      {"case", path},
      {"particles", e->size()},
      {"threads", e->threads()},
      {"dt_s", e->dt_s()},
      {"rayleigh_time_s", e->rayleigh_time_s()},
      {"steps", steps},
      {"time_s", e->time_s()},
      {"wall_s", wall_s},
      {"particle_steps_per_s", wall_s > 0 ? static_cast<double>(steps * e->size()) / wall_s : 0.0},
      {"kinetic_energy_j", e->kinetic_energy_j()},
      {"mean_coordination", e->mean_coordination()},
      {"rebuilds", e->rebuilds()}};
  nlohmann::json walls = nlohmann::json::object();
  for (std::size_t w = 0; w < e->wall_count(); ++w) {
    const Wall& wall = e->wall(w);
    const double n = static_cast<double>(std::max<std::uint64_t>(1, wall.load_steps()));
    walls[wall.name()] = {{"mean_force_n", {wall.force_n().x / n, wall.force_n().y / n, wall.force_n().z / n}},
                          {"mean_torque_nm", {wall.torque_nm().x / n, wall.torque_nm().y / n, wall.torque_nm().z / n}}};
  }
  summary["walls"] = walls;
  nlohmann::json probes = nlohmann::json::object();
  for (std::size_t k = 0; k < c.probes.size(); ++k) {
    const RegionProbe p = probe(*e, c.probes[k].region);
    probes[c.probes[k].name] = {{"packing_fraction", p.packing_fraction},
                                {"particles", p.particles},
                                {"mass_kg", p.mass_kg},
                                {"mean_packing_fraction_over_csv_samples",
                                 probe_samples > 0 ? probe_sum[k] / probe_samples : p.packing_fraction}};
  }
  summary["probes"] = probes;
  if (!dir.empty()) std::ofstream(dir / "summary.json") << summary.dump(2) << "\n";
  out << summary.dump(2) << "\n";
  return 0;
}

}  // namespace afsd::dem::cli
