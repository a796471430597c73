#!/bin/bash
# The screw-feeder DEM trends of the paper's section 3 (not CI): the rig of config/afsd-feeder.yaml,
# powder A, operating points run with `afsd-dem feeder`, collected into CSV and plotted with afsd-plot.
#
#   bench/dem-feeder-validation.sh [BUILD_DIR]            (default build; needs bin/afsd-dem, bin/afsd-plot)
#   env: DURATION=0.2 TRANSIENT=0.08 (s per point), FILL=28 (dem.fill_height_mm), TURNS=2 (dem.blade_turns),
#        JOBS=2 (single-thread runs in parallel), OUT=docs/figures/feeder, WORK=(temp dir; keeps the settled beds)
#
# Sweeps (section 3): gap 1..3.5 mm at U 20 mm/s, omega 100 rpm (Figs. 12, 13, Table 3); omega 10..120 rpm
# at gap 3 mm for U 10 and 20 mm/s (Figs. 18a, 19); the contracting outlet against the straight one at
# gap 3 mm, U 20 mm/s, omega 60 rpm (section 4). Writes $OUT/points.csv, one PNG per trend, and prints
# the table that docs/dem-feeder-validation.md quotes.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
DURATION=${DURATION:-0.2}
TRANSIENT=${TRANSIENT:-0.08}
FILL=${FILL:-28}
TURNS=${TURNS:-2}
JOBS=${JOBS:-2}
OUT=${OUT:-$ROOT/docs/figures/feeder}
WORK=${WORK:-$(mktemp -d /tmp/dem-feeder-validation.XXXXXX)}
DEM="$BUILD/bin/afsd-dem"
PLOT="$BUILD/bin/afsd-plot"
[ -x "$DEM" ] || { echo "no $DEM: build afsd-dem first" >&2; exit 1; }
[ -x "$PLOT" ] || { echo "no $PLOT: build afsd-plot first" >&2; exit 1; }
mkdir -p "$OUT" "$WORK/runs"

# The shipped config with this run's bed size.
cp -r "$ROOT/config/powders" "$WORK/"
sed -e "s/^  fill_height_mm: .*/  fill_height_mm: $FILL/" -e "s/^  blade_turns: .*/  blade_turns: $TURNS/" \
    -e 's|^  profile_file:.*||' "$ROOT/config/afsd-feeder.yaml" > "$WORK/feeder.yaml"

echo "# machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); work dir $WORK"
echo "# bed: fill $FILL mm, $TURNS blade turns; $DURATION s per point, averages after $TRANSIENT s"

# One line per point: name outlet gap_mm u_mm_s omega_rpm
{
  for gap in 1 1.5 2 2.5 3 3.5; do echo "gap-$gap straight $gap 20 100"; done
  for omega in 10 30 60 120; do echo "omega20-$omega straight 3 20 $omega"; done
  for omega in 10 30 60 100 120; do echo "omega10-$omega straight 3 10 $omega"; done
  echo "contracting-60 contracting 3 20 60"
} > "$WORK/points.txt"

# Settle each outlet's bed once before the parallel runs share it.
for outlet in straight contracting; do
  "$DEM" feeder --config "$WORK/feeder.yaml" --cache-dir "$WORK/cache" --outlet "$outlet" --gap-mm 3 \
    --duration-s 1e-5 --transient-s 0 --threads "$JOBS" --json > "$WORK/settle-$outlet.json"
done

run_point() {
  read -r name outlet gap u omega <<< "$1"
  [ -s "$WORK/runs/$name.json" ] && return 0
  "$DEM" feeder --config "$WORK/feeder.yaml" --cache-dir "$WORK/cache" --outlet "$outlet" --gap-mm "$gap" \
    --u-mm-s "$u" --omega-rpm "$omega" --duration-s "$DURATION" --transient-s "$TRANSIENT" --threads 1 --json \
    --csv "$WORK/runs/$name.csv" > "$WORK/runs/$name.json.tmp"
  mv "$WORK/runs/$name.json.tmp" "$WORK/runs/$name.json"
}
export -f run_point
export DEM WORK DURATION TRANSIENT
xargs -P "$JOBS" -I{} bash -c 'run_point "$@"' _ {} < "$WORK/points.txt"

python3 - "$WORK" "$OUT" "$ROOT/bench" <<'PY'
import json, sys, os
work, out = sys.argv[1], sys.argv[2]
sys.path.insert(0, sys.argv[3])
from feeder_points import write_csv
cols = ["name", "outlet", "gap_mm", "u_mm_s", "omega_rpm", "mfr_g_s", "nmfr_mm_s", "phi_cell1_mean", "phi_cell1_min",
        "phi_cell1_max", "phi_cell2_mean", "base_force_ratio_mean", "base_force_ratio_max", "screw_torque_n_m_mean",
        "jammed", "particles", "steps", "wall_s", "particle_steps_per_s"]
rows = []
for line in open(os.path.join(work, "points.txt")):
    name = line.split()[0]
    d = json.load(open(os.path.join(work, "runs", name + ".json")))
    d["name"] = name
    rows.append(d)
write_csv(os.path.join(out, "points.csv"), cols, rows)
def subset(fname, pred):
    write_csv(os.path.join(work, fname), cols, [d for d in rows if pred(d)])
subset("gap.csv", lambda d: d["name"].startswith("gap-"))
subset("omega.csv", lambda d: d["outlet"] == "straight" and d["gap_mm"] == 3 and
       (d["name"].startswith("omega") or d["name"] == "gap-3"))
print("| point | outlet | gap mm | U mm/s | omega rpm | MFR g/s | phi I mean (min-max) | phi II | base force ratio mean / max | torque N m | jammed | particles | wall s |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for d in rows:
    print(f"| {d['name']} | {d['outlet']} | {d['gap_mm']} | {d['u_mm_s']} | {d['omega_rpm']} | {d['mfr_g_s']:.3f} | "
          f"{d['phi_cell1_mean']:.3f} ({d['phi_cell1_min']:.3f}-{d['phi_cell1_max']:.3f}) | {d['phi_cell2_mean']:.3f} | "
          f"{d['base_force_ratio_mean']:.3g} / {d['base_force_ratio_max']:.3g} | {d['screw_torque_n_m_mean']:.3g} | "
          f"{'yes' if d['jammed'] else 'no'} | {d['particles']} | {d['wall_s']:.0f} |")
PY

"$PLOT" --csv "$WORK/gap.csv" --x gap_mm --y phi_cell1_mean,phi_cell1_min,phi_cell1_max --hline 0.6:phi_j \
  --title "Cell I packing fraction against the gap (U 20 mm/s, 100 rpm)" --xlabel "gap (mm)" --ylabel "packing fraction" \
  --out "$OUT/phi-cell1-vs-gap.png"
"$PLOT" --csv "$WORK/gap.csv" --x gap_mm --y base_force_ratio_mean,base_force_ratio_max --log-y \
  --title "Base force / bed weight against the gap (U 20 mm/s, 100 rpm)" --xlabel "gap (mm)" --ylabel "force ratio" \
  --out "$OUT/base-force-vs-gap.png"
"$PLOT" --csv "$WORK/gap.csv" --x gap_mm --y mfr_g_s \
  --title "MFR against the gap (U 20 mm/s, 100 rpm)" --xlabel "gap (mm)" --ylabel "MFR (g/s)" --out "$OUT/mfr-vs-gap.png"
"$PLOT" --csv "$WORK/omega.csv" --x omega_rpm --y mfr_g_s --group u_mm_s \
  --title "MFR against screw speed (gap 3 mm)" --xlabel "omega (rpm)" --ylabel "MFR (g/s)" --out "$OUT/mfr-vs-omega.png"
"$PLOT" --csv "$WORK/omega.csv" --x omega_rpm --y phi_cell2_mean --group u_mm_s \
  --title "Cell II packing fraction against screw speed (gap 3 mm)" --xlabel "omega (rpm)" --ylabel "packing fraction" \
  --out "$OUT/phi-cell2-vs-omega.png"
echo "# figures and points.csv in $OUT"
