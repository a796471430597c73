#include "tools/afsd-dem/sweep.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "config/csv_table.hpp"
#include "config/feeder_config.hpp"

namespace afsd::dem::cli {

namespace fs = std::filesystem;

namespace {

// One row of the grid, with the text the grid gives (so the names match bench/dem-sweep.sh's).
struct GridPoint {
  std::string u_mm_s, omega_rpm, gap_mm;
  std::string name() const { return "u" + u_mm_s + "-w" + omega_rpm + "-g" + gap_mm; }
};

// The grid through the project's CSV reader, each value in the range afsd-dem feeder accepts.
std::vector<GridPoint> read_grid(const fs::path& file) {
  const auto table = config::CsvTable::read(file, "sweep grid", "u_mm_s,omega_rpm,gap_mm");
  std::vector<GridPoint> grid;
  for (const auto& row : table.rows()) {
    table.number(row, 0, {0.0, 1000.0, "mm/s"});
    table.number(row, 1, {-3000.0, 3000.0, "rpm"});
    table.number(row, 2, {0.0, 50.0, "mm"});
    grid.push_back({row.fields[0], row.fields[1], row.fields[2]});
  }
  if (grid.empty()) throw config::ConfigError(file.string(), 0, "", "the grid has no points");
  return grid;
}

void write_atomically(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, file);
}

std::string quoted(const std::string& text) {
  std::string q(1, '\'');
  for (char c : text) {
    if (c == '\'') q.append("'\\''");
    else q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

// Runs argv, returns its standard output; a non-zero exit is an error with what it printed.
std::string run_capturing(const std::vector<std::string>& argv) {
  int out[2];
  if (::pipe(out) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::close(out[0]);
    ::close(out[1]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "afsd-dem: cannot run %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(out[1]);
  std::string text;
  char buf[512];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  ::close(out[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(argv[0] + " failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                             "): " + text);
  return text;
}

// sbatch --parsable prints "JOBID" or "JOBID;CLUSTER".
std::string submit(std::vector<std::string> argv) {
  std::string id = run_capturing(argv);
  id = id.substr(0, id.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("sbatch printed no job ID: '" + id + "'");
  return id;
}

// The job scripts, written into the shared directory: every path in them is absolute, so a task
// runs the same binary, config and grid from any node.
void write_job_scripts(const fs::path& dir, const fs::path& dem, const fs::path& config, const fs::path& cache,
                       const GridPoint& first) {
  const std::string d = quoted(dir.string()), bin = quoted(dem.string()), cfg = quoted(config.string()),
                    cache_dir = quoted(cache.string());
  write_atomically(
      dir / "settle-job.sh",
      "#!/bin/bash\n"
      "# Written by afsd-dem sweep --slurm: settles the bed once, before the array's tasks share it.\n"
      "set -euo pipefail\n"
      "cd " +
          d + "\n" + bin + " feeder --config " + cfg + " --cache-dir " + cache_dir + " --gap-mm " + first.gap_mm +
          " --duration-s 0.003 --transient-s 0.001 --fixed-duration --threads \"${SLURM_CPUS_PER_TASK:-1}\""
          " --json > settle.json\n");
  write_atomically(dir / "sweep-job.sh",
                   "#!/bin/bash\n"
                   "# Written by afsd-dem sweep --slurm: array task i runs row i of grid.csv (0: the first after the\n"
                   "# header). The result is renamed into place when the point ends, so a killed task leaves none.\n"
                   "set -uo pipefail\n"
                   "cd " +
                       d +
                       "\n"
                       "IFS=, read -r u omega gap <<< \"$(sed -n \"$((SLURM_ARRAY_TASK_ID + 2))p\" grid.csv)\"\n"
                       "name=\"u${u}-w${omega}-g${gap}\"\n"
                       "if " +
                       bin + " feeder --config " + cfg + " --cache-dir " + cache_dir +
                       " --gap-mm \"$gap\" --u-mm-s \"$u\""
                       " --omega-rpm \"$omega\" --threads \"${SLURM_CPUS_PER_TASK:-1}\" --json --csv \"runs/$name.csv\""
                       " > \"runs/$name.json.tmp\" 2> \"runs/$name.err\"; then\n"
                       "  mv \"runs/$name.json.tmp\" \"runs/$name.json\"\n"
                       "else\n"
                       "  status=$?\n"
                       "  rm -f \"runs/$name.json.tmp\"\n"
                       "  exit $status\n"
                       "fi\n");
  fs::permissions(dir / "settle-job.sh", fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  fs::permissions(dir / "sweep-job.sh", fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
}

// The first submission fixes the grid, the config (a copy of its folder, powders included) and the
// job scripts (binary, config and bed cache by absolute path) in the shared directory; a
// resubmission runs those, never what changed since.
void prepare_shared_dir(const SweepOptions& o, const fs::path& dir) {
  const fs::path grid_file = dir / "grid.csv";
  const fs::path config_dir = dir / "config";
  if (fs::exists(grid_file)) {
    if (!o.grid.empty())
      throw std::invalid_argument(
          "--grid: " + dir.string() +
          " already holds a sweep's grid.csv; resubmit with --missing or --only, or use a new --dir");
    if (!o.config_path.empty())
      throw std::invalid_argument("--config: " + dir.string() +
                                  " already holds the sweep's config; a resubmission runs that one");
    if (!o.cache_dir.empty())
      throw std::invalid_argument("--cache-dir: " + dir.string() +
                                  "'s job scripts name the sweep's bed cache; a resubmission uses that one");
  } else {
    if (o.grid.empty())
      throw std::invalid_argument("--grid: required for a new sweep (" + dir.string() + " holds none)");
    const auto grid = read_grid(o.grid);
    const fs::path config_file = o.config_path.empty() ? config::default_config_path() : fs::path(o.config_path);
    config::load_feeder_config(config_file);  // refused here, not in every task
    fs::create_directories(dir / "runs");
    fs::create_directories(dir / "slurm");
    fs::remove_all(config_dir);
    fs::copy(fs::absolute(config_file).parent_path(), config_dir, fs::copy_options::recursive);
    if (config_file.filename() != "afsd-feeder.yaml")
      fs::copy_file(config_file, config_dir / "afsd-feeder.yaml", fs::copy_options::overwrite_existing);
    std::string text = "u_mm_s,omega_rpm,gap_mm\n";
    for (const auto& p : grid) text += p.u_mm_s + "," + p.omega_rpm + "," + p.gap_mm + "\n";
    write_job_scripts(dir, fs::read_symlink("/proc/self/exe"), config_dir / "afsd-feeder.yaml",
                      o.cache_dir.empty() ? dir / "cache" : fs::absolute(o.cache_dir), grid.front());
    write_atomically(grid_file, text);  // last: its presence marks a complete sweep directory
  }
}

int submit_slurm(const SweepOptions& o) {
  if (o.dir.empty()) throw std::invalid_argument("--dir: required with --slurm (a directory every node sees)");
  if (o.missing && !o.only.empty()) throw std::invalid_argument("--missing and --only: give one of them");
  const fs::path dir = fs::absolute(o.dir);
  prepare_shared_dir(o, dir);
  const auto grid = read_grid(dir / "grid.csv");

  std::vector<std::size_t> tasks;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const bool wanted = o.only.empty() ? !o.missing || !fs::exists(dir / "runs" / (grid[i].name() + ".json"))
                                       : std::find(o.only.begin(), o.only.end(), grid[i].name()) != o.only.end();
    if (wanted) tasks.push_back(i);
  }
  for (const auto& name : o.only) {
    if (std::none_of(grid.begin(), grid.end(), [&](const GridPoint& p) { return p.name() == name; }))
      throw std::invalid_argument("--only: no point " + name + " in " + (dir / "grid.csv").string());
  }
  if (tasks.empty()) {
    std::cout << "every point of " << (dir / "grid.csv").string() << " has a result: nothing to submit\n";
    return 0;
  }
  std::string array;
  for (std::size_t t : tasks) {
    if (!array.empty()) array.push_back(',');
    array.append(std::to_string(t));
  }

  std::vector<std::string> common{"sbatch", "--parsable", "--cpus-per-task=" + std::to_string(o.cpus_per_task)};
  if (!o.partition.empty()) common.push_back("--partition=" + o.partition);
  if (o.time_limit_min > 0) common.push_back("--time=" + std::to_string(o.time_limit_min));
  auto settle = common;
  settle.insert(settle.end(), {"--job-name=afsd-dem-settle", "--output=" + (dir / "slurm" / "settle_%j.out").string(),
                               (dir / "settle-job.sh").string()});
  const std::string settle_id = submit(settle);
  auto sweep = common;
  sweep.insert(sweep.end(), {"--job-name=afsd-dem-sweep", "--array=" + array, "--dependency=afterok:" + settle_id,
                             "--output=" + (dir / "slurm" / "%A_%a.out").string(), (dir / "sweep-job.sh").string()});
  const std::string array_id = submit(sweep);
  std::cout << "submitted " << tasks.size() << " point(s) of " << grid.size() << " as job array " << array_id
            << " (tasks " << array << "), after the bed-settling job " << settle_id << "\n"
            << "collect: afsd-dem sweep --collect " << dir.string() << "\n";
  return 0;
}

std::string cell(const nlohmann::json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v.get<double>());
  return text;
}

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

int collect(const SweepOptions& o) {
  const fs::path dir = o.collect_dir;
  const auto grid = read_grid(o.grid.empty() ? dir / "grid.csv" : fs::path(o.grid));
  const fs::path out_dir = o.out_dir.empty() ? dir : fs::path(o.out_dir);
  std::string points = "u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed\n", jam = "u_mm_s,omega_rpm,gap_mm,jammed\n";
  std::vector<std::string> missing;
  std::size_t done = 0;
  for (const auto& p : grid) {
    const fs::path result = dir / "runs" / (p.name() + ".json");
    if (!fs::exists(result)) {
      const std::string err = last_line(dir / "runs" / (p.name() + ".err"));
      missing.push_back(p.name() + ": " +
                        (err.empty() ? "no result (not run yet, running, or its task was killed)" : "failed: " + err));
      continue;
    }
    nlohmann::json r;
    try {
      std::ifstream(result) >> r;
      const std::string key = cell(r.at("u_mm_s")) + "," + cell(r.at("omega_rpm")) + "," + cell(r.at("gap_mm"));
      points += key + "," + cell(r.at("mfr_g_s")) + "," + cell(r.at("jammed")) + "\n";
      jam += key + "," + cell(r.at("jammed")) + "\n";
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(result.string() + ": not an afsd-dem feeder result: " + e.what());
    }
    ++done;
  }
  fs::create_directories(out_dir);
  write_atomically(out_dir / "dem-sweep-points.csv", points);
  write_atomically(out_dir / "dem-sweep-jam.csv", jam);
  std::cout << done << " of " << grid.size() << " points: " << (out_dir / "dem-sweep-points.csv").string() << ", "
            << (out_dir / "dem-sweep-jam.csv").string() << "\n";
  if (missing.empty()) return 0;
  for (const auto& m : missing) std::cout << "  no result: " << m << "\n";
  if (fs::exists(dir / "sweep-job.sh"))  // a Slurm sweep's directory (bench/dem-sweep.sh resumes by itself)
    std::cout << "resubmit them: afsd-dem sweep --slurm --dir " << dir.string() << " --missing\n";
  return 3;
}

}  // namespace

int run_sweep(const SweepOptions& o) {
  if (o.slurm == !o.collect_dir.empty()) throw std::invalid_argument("sweep: give --slurm or --collect DIR");
  return o.slurm ? submit_slurm(o) : collect(o);
}

}  // namespace afsd::dem::cli
