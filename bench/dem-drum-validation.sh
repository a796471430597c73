#!/bin/bash
# Rotating-drum validation of the rolling resistance (paper section 2.2.3, Fig. 6): the time-averaged
# dynamic repose angle for a grid of mu_r and drum speeds. Long (minutes per point): not for CI.
#
#   bench/dem-drum-validation.sh [BUILD_DIR] [OUT_DIR]
#   env: MU_R="0.1 0.4" RPM="10 20" JOBS=2 STIFFNESS_SCALE=0.001 SETTLE_S=0.3 ROTATE_S=1.5 AVERAGE_FROM_S=1.0
#
# Writes OUT_DIR/drum.csv (mu_r, rpm, angle, sd, samples) and one angle time series per point.
set -euo pipefail
BUILD=${1:-build-dem}
OUT=${2:-out/drum}
MU_R=${MU_R:-"0.1 0.4"}
RPM=${RPM:-"10 20"}
JOBS=${JOBS:-2}
STIFFNESS_SCALE=${STIFFNESS_SCALE:-0.001}
SETTLE_S=${SETTLE_S:-0.3}
ROTATE_S=${ROTATE_S:-1.5}
AVERAGE_FROM_S=${AVERAGE_FROM_S:-1.0}
DEM="$BUILD/bin/afsd-dem"
mkdir -p "$OUT"

run_point() {
  local mu=$1 rpm=$2
  "$DEM" drum --rpm "$rpm" --mu-r "$mu" --threads 1 --stiffness-scale "$STIFFNESS_SCALE" --settle-s "$SETTLE_S" \
    --rotate-s "$ROTATE_S" --average-from-s "$AVERAGE_FROM_S" --csv "$OUT/series_mu${mu}_rpm${rpm}.csv" \
    --vtk "$OUT/final_mu${mu}_rpm${rpm}.vtk" --json > "$OUT/point_mu${mu}_rpm${rpm}.json"
}

running=0
for mu in $MU_R; do
  for rpm in $RPM; do
    run_point "$mu" "$rpm" &
    running=$((running + 1))
    if [ "$running" -ge "$JOBS" ]; then wait -n; running=$((running - 1)); fi
  done
done
wait

# The angle averaged over the samples from AVERAGE_FROM_S after the drum starts (the first rigid
# lift of the bed and its first avalanche come before that).
python3 - "$OUT" "$SETTLE_S" "$AVERAGE_FROM_S" <<'PY' | sort -t, -k1,1n -k2,2n > "$OUT/drum.csv.body"
import csv, glob, json, math, sys
out, settle, start = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
for point in glob.glob(f"{out}/point_*.json"):
    d = json.load(open(point))
    series = point.replace("point_", "series_").replace(".json", ".csv")
    a = [float(r["repose_angle_deg"]) for r in csv.DictReader(open(series)) if float(r["time_s"]) >= settle + start]
    mean = sum(a) / len(a)
    sd = math.sqrt(sum((x - mean) ** 2 for x in a) / max(1, len(a) - 1))
    print(f"{d['mu_r']},{d['rpm']},{mean:.2f},{sd:.2f},{len(a)}")
PY
{ echo "mu_r,rpm,repose_angle_deg,sd_deg,samples"; cat "$OUT/drum.csv.body"; } > "$OUT/drum.csv"
rm "$OUT/drum.csv.body"
cat "$OUT/drum.csv"
