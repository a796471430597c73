#!/bin/bash
# How the feeder DEM's results at 1 mm and 3 mm move with the values the paper does not give
# (docs/dem-twin.md, "Assumed values"): the bottom face's width (dem.funnel_wall_thickness_mm), the
# screw's bottom height, the fill height, and the time step (0.2 / 0.3 / 0.4 of the Rayleigh time).
# One value changed at a time from the shipped config; each variant settles its own bed (its key
# differs) and runs both points, each until its plateau. Long: not CI.
#
#   bench/dem-sensitivity.sh [BUILD_DIR]
#   env: JOBS=2 (the two points of a variant at a time), WORK=out/dem-sensitivity (kept: a variant
#        point whose JSON is there is not run again), VARIANTS (default: all below, as KEY=VALUE),
#        POINTS="20,100,1.0 10,100,3.0" (u_mm_s,omega_rpm,gap_mm)
#
# Prints one table row per variant and point and writes $WORK/sensitivity.csv.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
JOBS=${JOBS:-2}
WORK=${WORK:-$ROOT/out/dem-sensitivity}
POINTS=${POINTS:-20,100,1.0 10,100,3.0}
VARIANTS=${VARIANTS:-shipped funnel_wall_thickness_mm=1.0 funnel_wall_thickness_mm=4.0 screw_bottom_above_outlet_mm=2.0 screw_bottom_above_outlet_mm=6.0 fill_height_mm=20.0 fill_height_mm=36.0 rayleigh_fraction=0.3 rayleigh_fraction=0.4}
DEM="$BUILD/bin/afsd-dem"
[ -x "$DEM" ] || { echo "no $DEM: build it first" >&2; exit 1; }
mkdir -p "$WORK/runs"
echo "# machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); work dir $WORK"

for variant in $VARIANTS; do
  dir="$WORK/config-$variant"
  rm -rf "$dir"
  cp -r "$ROOT/config" "$dir"
  if [ "$variant" != shipped ]; then
    key=${variant%%=*}
    value=${variant#*=}
    grep -q "^  $key: " "$dir/afsd-feeder.yaml" || { echo "no dem.$key in the shipped config" >&2; exit 1; }
    sed -i "s/^  $key: [^ ]*/  $key: $value/" "$dir/afsd-feeder.yaml"
  fi
  # Settle the variant's bed once before its points share it.
  "$DEM" feeder --config "$dir/afsd-feeder.yaml" --cache-dir "$WORK/cache" --gap-mm 3 --duration-s 0.003 \
    --transient-s 0.001 --fixed-duration --threads "$JOBS" --json > "$WORK/settle-$variant.json"
  for point in $POINTS; do echo "$variant $point"; done
done > "$WORK/todo.txt"

run_point() {
  read -r variant point <<< "$1"
  IFS=, read -r u omega gap <<< "$point"
  local name="$variant-u$u-w$omega-g$gap"
  [ -s "$WORK/runs/$name.json" ] && return 0
  if "$DEM" feeder --config "$WORK/config-$variant/afsd-feeder.yaml" --cache-dir "$WORK/cache" --gap-mm "$gap" \
      --u-mm-s "$u" --omega-rpm "$omega" --threads 1 --json > "$WORK/runs/$name.json.tmp" 2> "$WORK/runs/$name.err"; then
    mv "$WORK/runs/$name.json.tmp" "$WORK/runs/$name.json"
  else
    echo "FAILED $name (see $WORK/runs/$name.err)" >&2
    rm -f "$WORK/runs/$name.json.tmp"
  fi
}
export -f run_point
export DEM WORK
xargs -P "$JOBS" -I{} bash -c 'run_point "$@"' _ {} < "$WORK/todo.txt"

python3 - "$WORK" "$ROOT/bench" <<'PY'
import json, os, sys
work = sys.argv[1]
sys.path.insert(0, sys.argv[2])
from feeder_points import write_csv
rows = []
for line in open(os.path.join(work, "todo.txt")).read().splitlines():
    variant, point = line.split()
    u, omega, gap = point.split(",")
    path = os.path.join(work, "runs", f"{variant}-u{u}-w{omega}-g{gap}.json")
    if not os.path.exists(path):
        continue
    j = json.load(open(path))
    j["variant"] = variant
    rows.append(j)
cols = ["variant", "u_mm_s", "omega_rpm", "gap_mm", "mfr_g_s", "mfr_eq12_g_s", "phi_cell1_mean", "jammed",
        "base_force_ratio_mean", "screw_torque_n_m_mean", "loaded_particles_mean", "stopped_by", "averaged_to_s",
        "particles", "dt_s", "wall_s"]
write_csv(os.path.join(work, "sensitivity.csv"), cols, rows)
print("| variant | point | MFR g/s | cell I | jammed | base force / weight | torque N m | > 2 N | stopped |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['variant']} | U {r['u_mm_s']:g}, {r['omega_rpm']:g} rpm, {r['gap_mm']:g} mm | {r['mfr_g_s']:.3f} | "
          f"{r['phi_cell1_mean']:.3f} | {'yes' if r['jammed'] else 'no'} | {r['base_force_ratio_mean']:.2f} | "
          f"{r['screw_torque_n_m_mean']:.2e} | {r['loaded_particles_mean']:.0f} | {r['stopped_by']} at {r['averaged_to_s']:.2f} s |")
PY
