#!/bin/bash
# MFR against screw speed at gap 3 mm for U 10 and 20 mm/s (the paper's Fig. 18a: flat, then linear,
# the knee rising with U), with the DEM runs long enough for the screw branch to show (not CI).
# The full bed of config/afsd-feeder.yaml, powder A; each point one `afsd-dem feeder` run from the
# settled bed; beside each, the reduced-order model's MFR and knee with the shipped coefficients
# (`afsd-model jam`).
#
#   bench/dem-feeder-knee.sh [BUILD_DIR]        (default build; needs bin/afsd-dem, afsd-model, afsd-plot)
#   env: DURATION=0.6 TRANSIENT=0.3 (s per point), OMEGAS="10 30 60 90 105 120", US="10 20",
#        JOBS=2 (single-thread runs in parallel, about 12 min each on this machine),
#        OUT=docs/figures/feeder, WORK=(temp dir; keeps the settled bed and every run's JSON and CSV)
#
# Writes $OUT/knee-points.csv and $OUT/mfr-vs-omega-knee.png and prints the table that
# docs/dem-feeder-validation.md quotes. A run already in $WORK/runs is not run again.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
DURATION=${DURATION:-0.6}
TRANSIENT=${TRANSIENT:-0.3}
OMEGAS=${OMEGAS:-10 30 60 90 105 120}
US=${US:-10 20}
JOBS=${JOBS:-2}
OUT=${OUT:-$ROOT/docs/figures/feeder}
WORK=${WORK:-$(mktemp -d /tmp/dem-feeder-knee.XXXXXX)}
DEM="$BUILD/bin/afsd-dem"
MODEL="$BUILD/bin/afsd-model"
PLOT="$BUILD/bin/afsd-plot"
for tool in "$DEM" "$MODEL" "$PLOT"; do [ -x "$tool" ] || { echo "no $tool: build it first" >&2; exit 1; }; done
mkdir -p "$OUT" "$WORK/runs"
CONFIG="$ROOT/config/afsd-feeder.yaml"

echo "# machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); work dir $WORK"
echo "# gap 3 mm; $DURATION s per point, averages after $TRANSIENT s"

# Settle the bed once before the parallel runs share it.
"$DEM" feeder --config "$CONFIG" --cache-dir "$WORK/cache" --gap-mm 3 --duration-s 1e-5 --transient-s 0 \
  --threads "$JOBS" --json > "$WORK/settle.json"

for u in $US; do for omega in $OMEGAS; do echo "$u $omega"; done; done > "$WORK/points.txt"
run_point() {
  read -r u omega <<< "$1"
  local name="u$u-w$omega"
  if [ ! -s "$WORK/runs/$name.json" ]; then
    "$DEM" feeder --config "$CONFIG" --cache-dir "$WORK/cache" --gap-mm 3 --u-mm-s "$u" --omega-rpm "$omega" \
      --duration-s "$DURATION" --transient-s "$TRANSIENT" --threads 1 --json --csv "$WORK/runs/$name.csv" \
      > "$WORK/runs/$name.json.tmp"
    mv "$WORK/runs/$name.json.tmp" "$WORK/runs/$name.json"
  fi
  "$MODEL" --config "$CONFIG" --json jam --gap-mm 3 --u-mm-s "$u" --omega-rpm "$omega" > "$WORK/runs/$name.model.json"
}
export -f run_point
export DEM MODEL CONFIG WORK DURATION TRANSIENT
xargs -P "$JOBS" -I{} bash -c 'run_point "$@"' _ {} < "$WORK/points.txt"

python3 - "$WORK" "$OUT" "$ROOT/bench" <<'PY'
import json, os, sys
work, out = sys.argv[1], sys.argv[2]
sys.path.insert(0, sys.argv[3])
from feeder_points import write_csv
cols = ["u_mm_s", "omega_rpm", "mfr_g_s", "model_mfr_g_s", "model_omega_knee_rpm", "model_jammed", "phi_cell1_mean",
        "phi_cell1_min", "phi_cell1_max", "phi_cell2_mean", "base_force_ratio_mean", "base_force_ratio_max",
        "screw_torque_n_m_mean", "jammed", "particles", "steps", "wall_s"]
rows = []
for line in open(os.path.join(work, "points.txt")):
    u, omega = line.split()
    name = f"u{u}-w{omega}"
    d = json.load(open(os.path.join(work, "runs", name + ".json")))
    m = json.load(open(os.path.join(work, "runs", name + ".model.json")))
    d.update(model_mfr_g_s=m["mfr_g_s"], model_omega_knee_rpm=m["omega_knee_rpm"], model_jammed=m["jammed"])
    rows.append(d)
write_csv(os.path.join(out, "knee-points.csv"), cols, rows)
print("| U mm/s | omega rpm | MFR g/s | model MFR g/s (knee rpm) | phi I mean (min-max) | phi II | base force ratio mean / max | torque N m | jammed | wall s |")
print("|---|---|---|---|---|---|---|---|---|---|")
for d in rows:
    model = f"{d['model_mfr_g_s']:.3f} ({d['model_omega_knee_rpm']:.0f}{', jammed' if d['model_jammed'] else ''})"
    print(f"| {d['u_mm_s']:g} | {d['omega_rpm']:g} | {d['mfr_g_s']:.3f} | {model} | "
          f"{d['phi_cell1_mean']:.3f} ({d['phi_cell1_min']:.3f}-{d['phi_cell1_max']:.3f}) | {d['phi_cell2_mean']:.3f} | "
          f"{d['base_force_ratio_mean']:.3g} / {d['base_force_ratio_max']:.3g} | {d['screw_torque_n_m_mean']:.3g} | "
          f"{'yes' if d['jammed'] else 'no'} | {d['wall_s']:.0f} |")
PY

"$PLOT" --csv "$OUT/knee-points.csv" --x omega_rpm --y mfr_g_s,model_mfr_g_s --group u_mm_s \
  --title "MFR against screw speed, gap 3 mm: DEM ($DURATION s runs) and the model" --xlabel "omega (rpm)" \
  --ylabel "MFR (g/s)" --out "$OUT/mfr-vs-omega-knee.png"
echo "# knee-points.csv and mfr-vs-omega-knee.png in $OUT"
