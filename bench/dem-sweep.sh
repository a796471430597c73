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
# --points`), $OUT/dem-sweep-jam.csv (u_mm_s,omega_rpm,gap_mm,jammed: `afsd-model fit --csv`),
# $OUT/dem-sweep-details.csv (every probe of every point) and prints `afsd-model fit` on the points.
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
for tool in "$DEM" "$MODEL"; do [ -x "$tool" ] || { echo "no $tool: build it first" >&2; exit 1; }; done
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

python3 - "$GRID" "$WORK" "$OUT" "$ROOT/bench" <<'PY'
import json, os, sys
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
    rows.append(json.load(open(path)))
write_csv(os.path.join(out, "dem-sweep-points.csv"), ["u_mm_s", "omega_rpm", "gap_mm", "mfr_g_s", "jammed"], rows)
write_csv(os.path.join(out, "dem-sweep-jam.csv"), ["u_mm_s", "omega_rpm", "gap_mm", "jammed"], rows)
cols = ["u_mm_s", "omega_rpm", "gap_mm", "mfr_g_s", "mfr_eq12_g_s", "jammed", "phi_cell1_mean", "phi_cell1_min",
        "phi_cell1_max", "phi_cell2_mean", "phi_cell2_free_mean", "base_force_ratio_mean", "base_force_ratio_max",
        "base_force_n_mean", "screw_torque_n_m_mean", "loaded_particles_mean", "stopped_by", "averaged_from_s",
        "averaged_to_s", "particles", "steps", "wall_s"]
write_csv(os.path.join(out, "dem-sweep-details.csv"), cols, rows)
print(f"# {len(rows)} points done" + (f"; not yet: {' '.join(missing)}" if missing else ""))
for r in rows:
    print(f"U {r['u_mm_s']:>4g} mm/s  omega {r['omega_rpm']:>5g} rpm  gap {r['gap_mm']:>4g} mm:  "
          f"MFR {r['mfr_g_s']:.3f} g/s (Eq. 12 {r['mfr_eq12_g_s']:.3f})  cell I {r['phi_cell1_mean']:.3f}  "
          f"base {r['base_force_ratio_mean']:.2f} x weight  {'JAMMED' if r['jammed'] else 'free'}  "
          f"({r['stopped_by']} at {r['averaged_to_s']:.3f} s)")
PY
if [ "$(wc -l < "$OUT/dem-sweep-jam.csv")" -gt 2 ]; then
  "$MODEL" --config "$CONFIG" fit --csv "$OUT/dem-sweep-jam.csv" || true
fi
