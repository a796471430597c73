#!/bin/bash
# One feeder operating point timed with several afsd-dem builds (or cases) side by side in one run,
# interleaved REPEAT times so each sees the same machine: particles, steps, wall time and
# particle-steps/s, medians, each against the first. Builds that run the same config write probe
# series that should agree; the script says whether they are identical. Long: not CI.
#
#   bench/dem-feeder-speed.sh LABEL=BUILD_DIR[:CONFIG] [LABEL=BUILD_DIR[:CONFIG] ...]
#     e.g. base=/tmp/build-base new=build   (CONFIG default config/afsd-feeder.yaml; an older
#     checkout's own config for the case as it was)
#   env: U_MM_S=20 OMEGA_RPM=100 GAP_MM=3 DURATION_S=1 TRANSIENT_S=0.1 THREADS=2 REPEAT=1, WORK=(temp dir; settled beds
#        in WORK/cache, settled before the timed runs)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 1 ] || { sed -n '2,12p' "$0"; exit 2; }
U_MM_S=${U_MM_S:-20}
OMEGA_RPM=${OMEGA_RPM:-100}
GAP_MM=${GAP_MM:-3}
DURATION_S=${DURATION_S:-1}
TRANSIENT_S=${TRANSIENT_S:-0.1}
THREADS=${THREADS:-2}
REPEAT=${REPEAT:-1}
WORK=${WORK:-$(mktemp -d /tmp/dem-feeder-speed.XXXXXX)}
mkdir -p "$WORK/cache"
declare -a labels bins configs
for spec in "$@"; do
  [[ "$spec" == *=* ]] || { echo "$spec: expected LABEL=BUILD_DIR[:CONFIG]" >&2; exit 2; }
  label=${spec%%=*}
  rest=${spec#*=}
  build=${rest%%:*}
  config=$ROOT/config/afsd-feeder.yaml
  [[ "$rest" == *:* ]] && config=${rest#*:}
  [ -x "$build/bin/afsd-dem" ] || { echo "$label: no $build/bin/afsd-dem (build the afsd-dem target)" >&2; exit 2; }
  [ -r "$config" ] || { echo "$label: no config $config" >&2; exit 2; }
  labels+=("$label")
  bins+=("$build/bin/afsd-dem")
  configs+=("$config")
done
echo "# machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); U $U_MM_S mm/s, $OMEGA_RPM rpm, gap $GAP_MM mm," \
  "$DURATION_S s fixed, $THREADS thread(s), $REPEAT round(s); work dir $WORK"
# One run of build K's afsd-dem feeder at the point's gap, with the arguments every run shares; an
# older afsd-dem has no --fixed-duration (it always ran the whole duration).
feeder() {
  local k=$1
  shift
  local fixed=()
  "${bins[$k]}" feeder --help | grep -q -- --fixed-duration && fixed=(--fixed-duration)
  "${bins[$k]}" feeder --config "${configs[$k]}" --cache-dir "$WORK/cache" --gap-mm "$GAP_MM" "${fixed[@]}" \
    --threads "$THREADS" --json "$@"
}
for k in "${!labels[@]}"; do  # settle each case's bed first (not timed)
  feeder "$k" --duration-s 0.001 --transient-s 0 > /dev/null
done
for r in $(seq 1 "$REPEAT"); do
  for k in "${!labels[@]}"; do
    name="${labels[$k]}-r$r"
    feeder "$k" --u-mm-s "$U_MM_S" --omega-rpm "$OMEGA_RPM" --duration-s "$DURATION_S" --transient-s "$TRANSIENT_S" \
      --csv "$WORK/$name.csv" > "$WORK/$name.json"
    echo "#   round $r ${labels[$k]}: $(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"{j['wall_s']:.1f} s wall, {j['particle_steps_per_s']:.4g} particle-steps/s\")" "$WORK/$name.json")"
  done
done
python3 - "$WORK" "$REPEAT" "${labels[@]}" -- "${configs[@]}" <<'PY'
import filecmp, json, statistics, sys
work, repeat = sys.argv[1], int(sys.argv[2])
sep = sys.argv.index("--")
labels, configs = sys.argv[3:sep], sys.argv[sep + 1:]
rows = []
for label in labels:
    runs = [json.load(open(f"{work}/{label}-r{r}.json")) for r in range(1, repeat + 1)]
    rows.append((label, runs[0]["particles"], runs[0]["steps"], runs[0]["dt_s"],
                 statistics.median(j["wall_s"] for j in runs), statistics.median(j["particle_steps_per_s"] for j in runs),
                 runs[0]["mfr_g_s"], runs[0]["phi_cell1_mean"]))
print("\n| build | particles at the end | steps | dt µs | wall s (median) | wall min | particle-steps/s | against the first | MFR g/s | cell I |")
print("|---|---|---|---|---|---|---|---|---|---|")
for label, n, steps, dt, wall, rate, mfr, phi in rows:
    print(f"| {label} | {n} | {steps} | {dt * 1e6:.3f} | {wall:.1f} | {wall / 60:.2f} | {rate:.4g} | {rate / rows[0][5]:.3f} | {mfr:.4f} | {phi:.4f} |")
for k in range(1, len(labels)):
    if configs[k] == configs[0]:
        same = filecmp.cmp(f"{work}/{labels[0]}-r1.csv", f"{work}/{labels[k]}-r1.csv", shallow=False)
        print(f"probe series {labels[k]} against {labels[0]} (same config): {'identical' if same else 'DIFFERENT'}")
PY
