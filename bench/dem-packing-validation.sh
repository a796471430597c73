#!/bin/bash
# Poured-bed packing fraction (Eq. 10 in a core cell away from walls and surface): the monodisperse
# settled bed of the LIGGGHTS benchmark, and a bed of powder A (ten classes) from a case file.
# Long (minutes): not for CI.
#
#   bench/dem-packing-validation.sh [BUILD_DIR] [OUT_DIR]      env: THREADS (default all cores)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build-dem}
OUT=${2:-out/packing}
THREADS=${THREADS:-0}
DEM="$BUILD/bin/afsd-dem"
mkdir -p "$OUT"

"$DEM" bench settled-bed --particles 10000 --settle-steps 150000 --steps 1000 --threads "$THREADS" --json \
  > "$OUT/settled-bed-mono.json"
sed "s|directory: out/poured-bed-powder-a|directory: $OUT/powder-a|" "$ROOT/bench/dem-cases/poured-bed-powder-a.yaml" \
  > "$OUT/poured-bed-powder-a.yaml"
"$DEM" run "$OUT/poured-bed-powder-a.yaml" --threads "$THREADS" > "$OUT/powder-a-summary.json"

python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
mono = json.load(open(f"{out}/settled-bed-mono.json"))
pa = json.load(open(f"{out}/powder-a-summary.json"))
print("bed,packing_fraction,mean_coordination,kinetic_energy_j")
print(f"mono 0.91 mm (settled-bed case),{mono['packing_fraction']:.4f},{mono['mean_coordination']:.3f},{mono['kinetic_energy_j']:.3g}")
core = pa["probes"]["core"]
print(f"powder A (10 classes),{core['packing_fraction']:.4f},{pa['mean_coordination']:.3f},{pa['kinetic_energy_j']:.3g}")
PY
