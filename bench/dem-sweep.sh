#!/bin/bash
# The DEM twin's own jam boundary: runs a grid of feeder operating points (the full case of
# config/afsd-feeder.yaml, powder A, each point until its plateau or dem.duration_s) JOBS at a time,
# writes the points in the formats `afsd-model calibrate` and `afsd-model fit` read, and fits the
# DEM's RF_crit beside Table 4's 5.0 (docs/dem-twin.md). Long: not CI.
#
#   bench/dem-sweep.sh [GRID.csv] [BUILD_DIR]
#     GRID: rows u_mm_s,omega_rpm,gap_mm, run in file order (default bench/dem-cases/paper-grid.csv,
#     the paper's 18-case DEM grid: U 10 and 20 mm/s, gap 1-3.5 mm, omega 10-120 rpm)
#   env: JOBS=2 (points at a time), THREADS=1 (engine threads per point), CONFIG=config/afsd-feeder.yaml,
#        WORK=out/dem-sweep (settled bed, one JSON and one probe CSV per point; kept, so a sweep that
#        was stopped goes on where it was: a point whose JSON is there is not run again),
#        OUT=docs/figures/feeder, COLLECT_ONLY=1 (write the CSVs from the points done so far)
#
# Writes $OUT/dem-sweep-points.csv (u_mm_s,omega_rpm,gap_mm,mfr_g_s,jammed: `afsd-model calibrate
# --points`) and $OUT/dem-sweep-jam.csv (u_mm_s,omega_rpm,gap_mm,jammed: `afsd-model fit --csv`), both
# by `afsd-dem sweep --collect` (the same layout as a Slurm sweep's, tools/afsd-dem/sweep.hpp),
# $OUT/dem-sweep-details.csv (every probe of every point), the paper's figures from the points done
# (afsd-plot, each with its CSV beside it: dem-fig12-base-force-vs-time, dem-fig13-cell1-vs-gap,
# dem-fig14-q-screw-vs-q-gap, dem-fig18a-mfr-vs-omega, dem-fig18b-mfr-vs-gap, dem-fig19-cell2-vs-omega)
# and prints `afsd-model fit` on the points.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
GRID=${1:-$ROOT/bench/dem-cases/paper-grid.csv}
BUILD=${2:-$ROOT/build}
JOBS=${JOBS:-2}
THREADS=${THREADS:-1}
CONFIG=${CONFIG:-$ROOT/config/afsd-feeder.yaml}
WORK=${WORK:-$ROOT/out/dem-sweep}
OUT=${OUT:-$ROOT/docs/figures/feeder}
DEM="$BUILD/bin/afsd-dem"
MODEL="$BUILD/bin/afsd-model"
PLOT="$BUILD/bin/afsd-plot"
for tool in "$DEM" "$MODEL" "$PLOT"; do [ -x "$tool" ] || { echo "no $tool: build it first" >&2; exit 1; }; done
[ -r "$GRID" ] || { echo "no grid $GRID" >&2; exit 1; }
[ "$(head -n1 "$GRID" | tr -d '\r')" = "u_mm_s,omega_rpm,gap_mm" ] || { echo "$GRID:1: header must be u_mm_s,omega_rpm,gap_mm" >&2; exit 1; }
mkdir -p "$OUT" "$WORK/runs"

if [ "${COLLECT_ONLY:-0}" != 1 ]; then
  echo "# machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); work dir $WORK; $JOBS at a time, $THREADS thread(s) each"
  # Settle the bed once, before the parallel runs share it.
  "$DEM" feeder --config "$CONFIG" --cache-dir "$WORK/cache" --gap-mm 3 --duration-s 0.003 --transient-s 0.001 \
    --fixed-duration --threads "$JOBS" --json > "$WORK/settle.json"
  run_point() {
    IFS=, read -r u omega gap <<< "$1"
    local name="u${u}-w${omega}-g${gap}"
    [ -s "$WORK/runs/$name.json" ] && return 0
    # Written under a temporary name and renamed when the point ends: a killed sweep leaves no half result.
    if "$DEM" feeder --config "$CONFIG" --cache-dir "$WORK/cache" --gap-mm "$gap" --u-mm-s "$u" --omega-rpm "$omega" \
        --threads "$THREADS" --json --csv "$WORK/runs/$name.csv" > "$WORK/runs/$name.json.tmp" 2> "$WORK/runs/$name.err"; then
      mv "$WORK/runs/$name.json.tmp" "$WORK/runs/$name.json"
      echo "done $name: $(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"{j['stopped_by']} at {j['averaged_to_s']:.3f} s, mfr {j['mfr_g_s']:.3f} g/s, cell I {j['phi_cell1_mean']:.3f}, jammed {j['jammed']}, wall {j['wall_s']:.0f} s\")" "$WORK/runs/$name.json")"
    else
      echo "FAILED $name (see $WORK/runs/$name.err)" >&2
      rm -f "$WORK/runs/$name.json.tmp"
    fi
  }
  export -f run_point
  export DEM CONFIG WORK THREADS
  tail -n +2 "$GRID" | tr -d '\r' | grep -v '^$' | xargs -P "$JOBS" -I{} bash -c 'run_point "$@"' _ {}
fi

# The two points CSVs through afsd-dem's collector (exit 3: some points have no result yet).
"$DEM" sweep --collect "$WORK" --grid "$GRID" --out-dir "$OUT" || [ $? = 3 ]
python3 - "$GRID" "$WORK" "$OUT" "$ROOT/bench" "$CONFIG" <<'PY'
import csv, json, math, os, sys
grid, work, out = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, sys.argv[4])
from feeder_points import write_csv
rows, missing = [], []
for line in open(grid).read().splitlines()[1:]:
    if not line.strip():
        continue
    u, omega, gap = line.strip().split(",")
    name = f"u{u}-w{omega}-g{gap}"
    path = os.path.join(work, "runs", name + ".json")
    if not os.path.exists(path):
        missing.append(name)
        continue
    row = json.load(open(path))
    row["name"] = name
    rows.append(row)
cols = ["u_mm_s", "omega_rpm", "gap_mm", "mfr_g_s", "mfr_eq12_g_s", "jammed", "phi_cell1_mean", "phi_cell1_min",
        "phi_cell1_max", "phi_cell2_mean", "phi_cell2_free_mean", "base_force_ratio_mean", "base_force_ratio_max",
        "base_force_n_mean", "screw_torque_n_m_mean", "loaded_particles_mean", "stopped_by", "averaged_from_s",
        "averaged_to_s", "particles", "steps", "wall_s"]
write_csv(os.path.join(out, "dem-sweep-details.csv"), cols, rows)

# The figures' data, each a CSV beside its PNG; a figure with fewer than two points is left out.
def figure(name, cols, subset):
    subset = sorted(subset, key=lambda r: tuple(r[c] for c in cols[:2]))
    if len(subset) >= 2:
        write_csv(os.path.join(out, name + ".csv"), cols, subset)
def at(u=None, omega=None, gap=None):
    return [r for r in rows if (u is None or r["u_mm_s"] == u) and (omega is None or r["omega_rpm"] == omega)
            and (gap is None or r["gap_mm"] == gap)]
figure("dem-fig13-cell1-vs-gap", ["omega_rpm", "gap_mm", "phi_cell1_mean", "phi_cell1_min", "phi_cell1_max"],
       [r for r in at(u=20) if r["omega_rpm"] in (10, 100)])
figure("dem-fig18a-mfr-vs-omega", ["u_mm_s", "omega_rpm", "mfr_g_s", "nmfr_mm_s", "jammed"],
       [r for r in at(gap=3.0) if not r["jammed"]])
figure("dem-fig18b-mfr-vs-gap", ["omega_rpm", "gap_mm", "mfr_g_s", "mfr_eq12_g_s", "jammed"], at(u=20, omega=100))
figure("dem-fig19-cell2-vs-omega", ["u_mm_s", "omega_rpm", "phi_cell2_mean", "phi_cell2_free_mean"], at(gap=3.0))
# Fig. 12: the base force over the bed weight against time at 1, 2 and 3.5 mm (U 20, 100 rpm).
series = []
for r in at(u=20, omega=100):
    if r["gap_mm"] not in (1.0, 2.0, 3.5):
        continue
    with open(os.path.join(work, "runs", r["name"] + ".csv")) as f:
        for s in csv.DictReader(f):
            series.append({"gap_mm": r["gap_mm"], "time_s": float(s["time_s"]),
                           "base_force_ratio": max(float(s["base_force_ratio"]), 1e-3)})
if len({s["gap_mm"] for s in series}) >= 2:
    write_csv(os.path.join(out, "dem-fig12-base-force-vs-time.csv"), ["gap_mm", "time_s", "base_force_ratio"], series)
# Fig. 14: Eq. (11) against Eq. (12) (phi_th 0.5, L_eff = p - t_s) from the config's rig and powder.
def key(text, k):
    return next(l.split(":", 1)[1].split("#")[0].strip() for l in text.splitlines() if l.strip().startswith(k + ":"))
cfg = open(sys.argv[5]).read()
d_i, d_s, p, t_s = (float(key(cfg, k)) for k in ("funnel_inner_diameter_mm", "shaft_diameter_mm", "pitch_mm",
                                                   "blade_thickness_mm"))
powder = key(cfg, "powder")
d_p = float(key(open(os.path.join(os.path.dirname(sys.argv[5]), "powders", powder + ".yaml")).read(), "d50_mm"))
q = []
for r in rows:
    q_screw = math.pi / 4 * (d_i**2 - d_s**2) * (p - t_s) * r["omega_rpm"] / 60 * 0.5
    q_gap = r["u_mm_s"] * max(r["gap_mm"] - d_p, 0.0) * d_i * 0.5
    q.append({"jammed": int(r["jammed"]), "q_gap_mm3_s": q_gap, "q_screw_mm3_s": q_screw})
figure("dem-fig14-q-screw-vs-q-gap", ["jammed", "q_gap_mm3_s", "q_screw_mm3_s"], q)

print(f"# {len(rows)} points done" + (f"; not yet: {' '.join(missing)}" if missing else ""))
for r in rows:
    print(f"U {r['u_mm_s']:>4g} mm/s  omega {r['omega_rpm']:>5g} rpm  gap {r['gap_mm']:>4g} mm:  "
          f"MFR {r['mfr_g_s']:.3f} g/s (Eq. 12 {r['mfr_eq12_g_s']:.3f})  cell I {r['phi_cell1_mean']:.3f}  "
          f"base {r['base_force_ratio_mean']:.2f} x weight  {'JAMMED' if r['jammed'] else 'free'}  "
          f"({r['stopped_by']} at {r['averaged_to_s']:.3f} s)")
PY
plot() {  # plot NAME afsd-plot-arguments...: only where the figure's CSV was written
  local name=$1; shift
  [ -s "$OUT/$name.csv" ] && "$PLOT" --csv "$OUT/$name.csv" --out "$OUT/$name.png" "$@"
  return 0
}
plot dem-fig12-base-force-vs-time --x time_s --y base_force_ratio --group gap_mm --lines --log-y \
  --title "Fig. 12: base force / bed weight (U 20 mm/s, 100 rpm)" --xlabel "time (s)" --ylabel "force ratio"
plot dem-fig13-cell1-vs-gap --x gap_mm --y phi_cell1_mean,phi_cell1_min,phi_cell1_max --group omega_rpm \
  --hline 0.6:phi_j --hline 0.634:phi_RCP --title "Fig. 13: cell I packing fraction (U 20 mm/s)" \
  --xlabel "gap (mm)" --ylabel "packing fraction"
plot dem-fig14-q-screw-vs-q-gap --x q_gap_mm3_s --y q_screw_mm3_s --group jammed --points \
  --title "Fig. 14: Eq. (11) against Eq. (12), DEM verdicts" --xlabel "Q_gap (mm3/s)" --ylabel "Q_screw (mm3/s)"
plot dem-fig18a-mfr-vs-omega --x omega_rpm --y mfr_g_s --group u_mm_s \
  --title "Fig. 18a: MFR against screw speed (gap 3 mm, free points)" --xlabel "omega (rpm)" --ylabel "MFR (g/s)"
plot dem-fig18b-mfr-vs-gap --x gap_mm --y mfr_g_s,mfr_eq12_g_s \
  --title "Fig. 18b: MFR against the gap (U 20 mm/s, 100 rpm)" --xlabel "gap (mm)" --ylabel "MFR (g/s)"
plot dem-fig19-cell2-vs-omega --x omega_rpm --y phi_cell2_mean,phi_cell2_free_mean --group u_mm_s \
  --title "Fig. 19: cell II packing fraction (gap 3 mm)" --xlabel "omega (rpm)" --ylabel "packing fraction"
if [ "$(wc -l < "$OUT/dem-sweep-jam.csv")" -gt 2 ]; then
  "$MODEL" --config "$CONFIG" fit --csv "$OUT/dem-sweep-jam.csv" || true
fi
