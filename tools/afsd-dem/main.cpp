// afsd-dem: the DEM engine at the command line.
//   afsd-dem run CASE.yaml [--pvd DIR]  run a case file (--pvd: a ParaView time series)
//   afsd-dem bench settled-bed ...      the settled-bed benchmark (bench/liggghts/in.settled-bed)
//   afsd-dem drum --rpm 10 --mu-r 0.4   rotating-drum dynamic repose angle (paper section 2.2.3)
//   afsd-dem feeder --gap-mm 3 ...      one operating point of the screw feeder (paper section 3)
//   afsd-dem export-stl --part screw    the feeder's geometry for LIGGGHTS or ParaView
//   afsd-dem worker --config FILE       serve the daemon's dem.mode remote (worker.cpp)
//   afsd-dem sweep --slurm | --collect  a grid of points on Slurm, and its points CSV (sweep.cpp)
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "models/dem/io/checkpoint.hpp"
#include "models/dem/io/vtk.hpp"
#include "models/dem/scenarios.hpp"
#include "models/yaml/yaml_reader.hpp"
#include "tools/afsd-dem/feeder.hpp"
#include "tools/afsd-dem/progress.hpp"
#include "tools/afsd-dem/run_case.hpp"
#include "tools/afsd-dem/sweep.hpp"
#include "tools/afsd-dem/worker.hpp"

namespace {

using namespace afsd::dem;
using nlohmann::json;

// CPU time of all threads: on a shared machine it is a steadier figure than wall time.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct BenchOptions {
  std::size_t particles = 10000;
  std::uint64_t settle_steps = 150000;
  std::uint64_t steps = 20000;
  int threads = 0;
  bool json = false;
  std::string save_settled, load_settled;
};

int bench_settled_bed(const BenchOptions& o) {
  SettledBedCase c;
  c.particles = o.particles;
  c.threads = o.threads > 0 ? o.threads : hardware_threads();
  auto e = make_settled_bed(c);
  if (e->size() != o.particles) {
    std::fprintf(stderr, "afsd-dem: only %zu of %zu particles fit the insertion region\n", e->size(), o.particles);
    return 1;
  }
  if (!o.load_settled.empty()) {
    io::load_checkpoint(*e, o.load_settled);
  } else {
    cli::Progress("settle").run(*e, o.settle_steps);
    if (!o.save_settled.empty()) io::save_checkpoint(*e, o.save_settled);
  }
  const std::uint64_t rebuilds_before = e->rebuilds();
  const double cpu_start_s = process_cpu_s();
  const auto start = std::chrono::steady_clock::now();
  e->run(o.steps);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu_s = process_cpu_s() - cpu_start_s;
  const double rate = static_cast<double>(e->size()) * static_cast<double>(o.steps) / wall_s;
  json out = {{"case", "settled-bed"},
              {"particles", e->size()},
              {"steps", o.steps},
              {"threads", e->threads()},
              {"dt_s", e->dt_s()},
              {"rayleigh_time_s", e->rayleigh_time_s()},
              {"wall_s", wall_s},
              {"cpu_s", cpu_s},
              {"particle_steps_per_s", rate},
              {"mean_coordination", e->mean_coordination()},
              {"packing_fraction", settled_bed_packing_fraction(*e)},
              {"kinetic_energy_j", e->kinetic_energy_j()},
              {"neighbour_pairs", e->neighbour_pairs()},
              {"rebuilds_timed", e->rebuilds() - rebuilds_before},
              {"memory_bytes_per_particle", static_cast<double>(e->memory_bytes()) / static_cast<double>(e->size())}};
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    for (const auto& [k, v] : out.items()) std::cout << k << ": " << v << "\n";
  }
  return 0;
}

struct DrumOptions {
  DrumCase c;
  double settle_s = 0.3;
  double rotate_s = 3.0;
  double average_from_s = 1.0;  // after the drum starts
  double sample_every_s = 0.02;
  int threads = 0;
  bool json = false;
  std::string csv, vtk;
};

int drum(DrumOptions o) {
  o.c.threads = o.threads > 0 ? o.threads : hardware_threads();
  auto e = make_drum(o.c);
  double mass = 0.0;
  for (std::size_t i = 0; i < e->size(); ++i) mass += e->mass_kg(i);
  cli::Progress("pour").run(*e, static_cast<std::uint64_t>(o.settle_s / e->dt_s()));
  start_drum(*e, o.c);
  const double t0 = e->time_s();
  std::vector<double> angles;
  std::ofstream csv;
  if (!o.csv.empty()) {
    csv.open(o.csv);
    csv << "time_s,repose_angle_deg,kinetic_energy_j,torque_y_nm\n";
  }
  const auto chunk = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(o.sample_every_s / e->dt_s()));
  cli::Progress("drum").run(*e, static_cast<std::uint64_t>(o.rotate_s / e->dt_s()), chunk, [&] {
    const double angle = drum_repose_angle_deg(*e);
    if (e->time_s() - t0 >= o.average_from_s) angles.push_back(angle);
    if (csv) {
      double torque = 0.0;
      for (std::size_t w = 0; w < e->wall_count(); ++w) torque += e->wall(w).step_torque_nm().y;
      csv << e->time_s() << "," << angle << "," << e->kinetic_energy_j() << "," << torque << "\n";
    }
  });
  if (!o.vtk.empty()) io::write_particles_vtk(o.vtk, *e);
  double mean = 0.0, var = 0.0;
  for (double a : angles) mean += a;
  mean /= std::max<std::size_t>(1, angles.size());
  for (double a : angles) var += (a - mean) * (a - mean);
  const double sd = angles.size() > 1 ? std::sqrt(var / static_cast<double>(angles.size() - 1)) : 0.0;
  json out = {{"case", "drum"},
              {"rpm", o.c.rpm},
              {"mu_r", o.c.rolling_friction},
              {"particles", e->size()},
              {"mass_g", mass * 1e3},
              {"dt_s", e->dt_s()},
              {"youngs_modulus_pa", e->config().materials[0].youngs_modulus_pa},
              {"rotate_s", o.rotate_s},
              {"samples", angles.size()},
              {"repose_angle_deg", mean},
              {"repose_angle_sd_deg", sd}};
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("dynamic repose angle %.2f deg (sd %.2f over %zu samples), rpm %.1f, mu_r %.2f, %zu particles\n", mean,
                sd, angles.size(), o.c.rpm, o.c.rolling_friction, e->size());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"afsd-dem: discrete element simulation of the AFSD powder screw feeder"};
  app.require_subcommand(1);

  std::string case_path;
  int run_threads = 0;
  cli::PvdOutput run_pvd;
  auto* run = app.add_subcommand("run", "run a case file");
  run->add_option("case", case_path, "case file (YAML)")->required();
  run->add_option("--threads", run_threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  run->add_option("--pvd", run_pvd.dir, "write a ParaView time series (dem-case.pvd and .vtu files) here");
  run->add_option("--snapshot-every-s", run_pvd.every_s, "--pvd snapshot interval, simulated s")
      ->check(CLI::Range(1e-6, 100.0));

  BenchOptions bench;
  auto* bench_cmd = app.add_subcommand("bench", "benchmarks");
  bench_cmd->require_subcommand(1);
  auto* bed = bench_cmd->add_subcommand("settled-bed", "the settled-bed case of bench/liggghts/in.settled-bed");
  bed->add_option("--particles", bench.particles, "spheres of 0.91 mm")->check(CLI::Range(1, 100000));
  bed->add_option("--settle-steps", bench.settle_steps, "untimed pour-and-settle steps");
  bed->add_option("--steps", bench.steps, "timed steps of the settled bed")->check(CLI::PositiveNumber);
  bed->add_option("--threads", bench.threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  bed->add_flag("--json", bench.json, "print JSON");
  bed->add_option("--save-settled", bench.save_settled, "write a checkpoint of the settled bed");
  bed->add_option("--load-settled", bench.load_settled, "start from a settled-bed checkpoint (skips settling)");

  DrumOptions drum_opt;
  auto* drum_cmd = app.add_subcommand("drum", "rotating drum, dynamic repose angle (section 2.2.3)");
  drum_cmd->add_option("--rpm", drum_opt.c.rpm, "drum speed")->check(CLI::Range(0.0, 200.0));
  drum_cmd->add_option("--mu-r", drum_opt.c.rolling_friction, "rolling friction coefficient")
      ->check(CLI::Range(0.0, 2.0));
  drum_cmd->add_option("--mass-g", drum_opt.c.mass_kg, "powder mass in the drum, g")
      ->check(CLI::PositiveNumber)
      ->transform([](const std::string& s) { return std::to_string(std::stod(s) * 1e-3); });
  drum_cmd->add_option("--stiffness-scale", drum_opt.c.stiffness_scale, "factor on Table 2's Young's modulus")
      ->check(CLI::Range(1e-6, 1.0));
  drum_cmd->add_option("--settle-s", drum_opt.settle_s, "pour and settle before turning, s");
  drum_cmd->add_option("--rotate-s", drum_opt.rotate_s, "turning time, s");
  drum_cmd->add_option("--average-from-s", drum_opt.average_from_s, "average the angle from this time after start, s");
  drum_cmd->add_option("--seed", drum_opt.c.seed, "insertion seed");
  drum_cmd->add_option("--threads", drum_opt.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  drum_cmd->add_option("--csv", drum_opt.csv, "write the angle time series");
  drum_cmd->add_option("--vtk", drum_opt.vtk, "write the final particles as VTK");
  drum_cmd->add_flag("--json", drum_opt.json, "print JSON");

  cli::FeederOptions feeder;
  auto* feeder_cmd =
      app.add_subcommand("feeder", "one operating point of the screw-feeder case (from the daemon's config)");
  feeder_cmd->add_option("--config", feeder.config_path, "feeder config (default: the shipped one)");
  feeder_cmd->add_option("--powder", feeder.powder, "powder name or file (default: the config's)");
  feeder_cmd->add_option("--gap-mm", feeder.point.gap_mm, "gap delta between funnel outlet and base")
      ->check(CLI::Range(0.0, 50.0));
  feeder_cmd->add_option("--u-mm-s", feeder.point.u_mm_s, "traverse speed U")->check(CLI::Range(0.0, 1000.0));
  feeder_cmd->add_option("--omega-rpm", feeder.point.omega_rpm, "screw speed")->check(CLI::Range(-3000.0, 3000.0));
  feeder_cmd->add_option("--duration-s", feeder.duration_s, "simulated time (default: dem.duration_s)")
      ->check(CLI::Range(1e-6, 100.0));
  feeder_cmd
      ->add_option("--transient-s", feeder.transient_s, "start-up skipped by the averages (default: dem.transient_s)")
      ->check(CLI::Range(0.0, 100.0));
  auto* until_steady = feeder_cmd->add_flag(
      "--until-steady", feeder.until_steady,
      "stop once cell I packing, MFR and base force reach a plateau, at most --duration-s (default: dem.until_steady)");
  feeder_cmd->add_flag("--fixed-duration", feeder.fixed_duration, "run the whole --duration-s")->excludes(until_steady);
  feeder_cmd->add_option("--steady-window-s", feeder.steady_window_s, "plateau window (default: dem.steady_window_s)")
      ->check(CLI::Range(1e-6, 50.0));
  feeder_cmd->add_option("--threads", feeder.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  feeder_cmd->add_option("--outlet", feeder.outlet, "funnel outlet (default: dem.outlet)")
      ->check(CLI::IsMember({"straight", "contracting"}));
  feeder_cmd->add_option("--cache-dir", feeder.cache_dir, "settled beds (default: dem.cache_dir or the user cache)");
  feeder_cmd->add_option("--vtk-dir", feeder.vtk_dir, "write particle snapshots and wall meshes here (legacy VTK)");
  feeder_cmd->add_option("--pvd", feeder.pvd_dir,
                         "write a ParaView time series here: feeder.pvd, particles and walls in their pose (.vtu)");
  feeder_cmd->add_option("--snapshot-every-s,--vtk-every-s", feeder.snapshot_every_s, "snapshot interval, simulated s")
      ->check(CLI::Range(1e-6, 100.0));
  feeder_cmd->add_option("--csv", feeder.csv, "write the probe time series");
  feeder_cmd->add_flag("--json", feeder.json, "print JSON");

  cli::ExportOptions export_opt;
  auto* export_cmd = app.add_subcommand("export-stl", "write the feeder's screw or funnel as STL");
  export_cmd->add_option("--config", export_opt.config_path, "feeder config (default: the shipped one)");
  export_cmd->add_option("--part", export_opt.part, "screw or funnel")
      ->required()
      ->check(CLI::IsMember({"screw", "funnel"}));
  export_cmd->add_option("--outlet", export_opt.outlet, "funnel outlet (default: dem.outlet)")
      ->check(CLI::IsMember({"straight", "contracting"}));
  export_cmd->add_option("--out", export_opt.out, "output file (default: PART.stl in the current directory)");
  export_cmd->add_option("--units", export_opt.units, "length unit of the file")->check(CLI::IsMember({"mm", "m"}));
  export_cmd->add_flag("--ascii", export_opt.ascii, "ASCII STL (default binary)");

  cli::SweepOptions sweep;
  auto* sweep_cmd = app.add_subcommand("sweep", "a grid of feeder points as a Slurm job array, and their points CSV");
  auto* slurm = sweep_cmd->add_flag("--slurm", sweep.slurm, "submit the grid (or what is missing of it) to Slurm");
  sweep_cmd->add_option("--collect", sweep.collect_dir, "write the points CSVs of the sweep in DIR")->excludes(slurm);
  sweep_cmd->add_option("--grid", sweep.grid,
                        "rows u_mm_s,omega_rpm,gap_mm (a new sweep; --collect: default DIR/grid.csv)");
  sweep_cmd->add_option("--dir", sweep.dir, "the sweep's shared directory (every node sees it at this path)");
  sweep_cmd->add_option("--config", sweep.config_path, "feeder config the points run (default: the shipped one)");
  sweep_cmd->add_option("--cache-dir", sweep.cache_dir, "settled beds, seen by every node (default: DIR/cache)");
  sweep_cmd->add_option("--cpus-per-task", sweep.cpus_per_task, "engine threads per point")->check(CLI::Range(1, 1024));
  sweep_cmd->add_option("--partition", sweep.partition, "Slurm partition (default: the cluster's)");
  sweep_cmd->add_option("--time-limit-min", sweep.time_limit_min, "wall-time limit per task (default: the partition's)")
      ->check(CLI::Range(1, 100000));
  sweep_cmd->add_flag("--missing", sweep.missing, "resubmit only the points without a result");
  sweep_cmd->add_option("--only", sweep.only, "resubmit these points (uU-wOMEGA-gGAP)")->delimiter(',');
  sweep_cmd->add_option("--out-dir", sweep.out_dir, "--collect: where the CSVs go (default: DIR)");

  cli::WorkerOptions worker_opt;
  auto* worker_cmd = cli::add_worker_command(app, worker_opt);

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) return cli::run_case(case_path, run_threads > 0 ? run_threads : hardware_threads(), run_pvd, std::cout);
    if (*bed) return bench_settled_bed(bench);
    if (*drum_cmd) return drum(drum_opt);
    if (*feeder_cmd) return cli::run_feeder(feeder);
    if (*export_cmd) return cli::export_stl(export_opt);
    if (*worker_cmd) return cli::run_worker(worker_opt);
    if (*sweep_cmd) return cli::run_sweep(sweep);
  } catch (const afsd::config::ConfigError& e) {
    std::fprintf(stderr, "afsd-dem: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "afsd-dem: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "afsd-dem: %s\n", e.what());
    return 1;
  }
  return 0;
}
