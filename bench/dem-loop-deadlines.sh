#!/usr/bin/env bash
# Does the background DEM cost the real-time loop deadlines? afsd-feederd on simulated drives, feeding
# at U 20 mm/s, 100 rpm, 500 Hz, in four modes run one after the other, ROUNDS times interleaved so the
# machine's own hiccups fall on every mode alike:
#   off     dem.mode off (the baseline)
#   spin    dem.mode off beside a busy loop at SCHED_IDLE in another process (any background CPU load)
#   settle  dem.mode thread with an empty cache: the DEM thread pours and settles the full bed, then runs
#   point   dem.mode thread with a settled bed in the cache: the DEM thread runs the 0.5 s point
# Per run: loop cycles and overruns (the daemon's own count, logged at exit) and the time the
# hypervisor stole from this VM's CPUs in the same window (/proc/stat "steal", both CPUs): on a
# shared VM the loop misses deadlines when the host takes a vCPU away, whatever runs inside.
#
# Usage: bench/dem-loop-deadlines.sh [build dir, default build]
# env: ROUNDS=2, RUN_S=150 (seconds per run), WORK=(temp dir; keeps the logs and the settled bed)
# Run as root so the loop gets SCHED_FIFO and locked memory, as under the shipped systemd unit.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
ROUNDS=${ROUNDS:-2}
RUN_S=${RUN_S:-150}
WORK=${WORK:-$(mktemp -d /tmp/dem-loop-deadlines.XXXXXX)}
for tool in afsd-feederd afsd-cmd afsd-dem; do
  [ -x "$BUILD/bin/$tool" ] || { echo "no $BUILD/bin/$tool: build first" >&2; exit 1; }
done
mkdir -p "$WORK/logs"

domain=$((150 + RANDOM % 50))
cp -r "$ROOT/config/powders" "$ROOT/config/fastdds-profile.xml" "$WORK/"
for mode in off thread; do
  sed -e "s/^  domain_id: 0 /  domain_id: $domain /" -e "s/^  mode: thread /  mode: $mode /" \
    "$ROOT/config/afsd-feeder.yaml" > "$WORK/dem-$mode.yaml"
  grep -q "^  mode: $mode " "$WORK/dem-$mode.yaml" || { echo "could not set dem.mode $mode" >&2; exit 1; }
done

# The bed for the point runs, settled once (the same key the daemon computes from the same config).
"$BUILD/bin/afsd-dem" feeder --config "$WORK/dem-thread.yaml" --cache-dir "$WORK/cache-settled" --gap-mm 3 \
  --duration-s 1e-5 --transient-s 0 --threads 2 --json > "$WORK/settle.json"

steal_ticks() { awk '/^cpu /{print $9}' /proc/stat; }
ticks_per_s=$(getconf CLK_TCK)

run_once() {  # mode tag
  local mode=$1 tag=$2 config=$WORK/dem-thread.yaml cache=$WORK/cache-settled spinner=
  case $mode in
    off|spin) config=$WORK/dem-off.yaml ;;
    settle) cache=$WORK/cache-empty; rm -rf "$cache" ;;
  esac
  local steal0; steal0=$(steal_ticks)
  if [ "$mode" = spin ]; then
    chrt -i 0 timeout $((RUN_S + 5)) sh -c 'while :; do :; done' &
    spinner=$!
  fi
  CACHE_DIRECTORY=$cache "$BUILD/bin/afsd-feederd" --config "$config" --duration-s "$RUN_S" > "$WORK/logs/$tag.log" 2>&1 &
  local daemon=$!
  sleep 2
  "$BUILD/bin/afsd-cmd" --config "$config" enable > /dev/null
  "$BUILD/bin/afsd-cmd" --config "$config" set --omega-rpm 100 --u-mm-s 20 > /dev/null
  wait "$daemon"
  [ -n "$spinner" ] && { kill "$spinner" 2>/dev/null || true; wait "$spinner" 2>/dev/null || true; }
  local steal1; steal1=$(steal_ticks)
  local counts; counts=$(grep -o 'after [0-9]* cycles, [0-9]* overruns' "$WORK/logs/$tag.log" | tr -dc '0-9 ' | xargs)
  [ -n "$counts" ] || { echo "$tag: the daemon did not stop in sequence, see $WORK/logs/$tag.log" >&2; exit 1; }
  local dem=""
  grep -q "dem: case 1 " "$WORK/logs/$tag.log" && dem="point done"
  grep -q "dem: bed settled" "$WORK/logs/$tag.log" && dem="settled $dem"
  printf '%-8s %-8s %8s %9s %10.0f   %s\n' "$tag" "$mode" ${counts} \
    "$(echo "($steal1 - $steal0) * 1000 / $ticks_per_s" | bc -l)" "$dem" | tee -a "$WORK/runs.txt"
}

echo "# machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); $RUN_S s per run, $ROUNDS rounds; work dir $WORK"
printf '%-8s %-8s %8s %9s %10s\n' run mode cycles overruns steal_ms
: > "$WORK/runs.txt"
for round in $(seq "$ROUNDS"); do
  for mode in off settle spin point; do run_once "$mode" "$mode$round"; done
done
echo "# per mode: runs, cycles, overruns, steal_ms (sums)"
awk '{c[$2]+=$3; o[$2]+=$4; s[$2]+=$5; n[$2]++} END {for (m in n) printf "%-8s %d %d %d %.0f\n", m, n[m], c[m], o[m], s[m]}' \
  "$WORK/runs.txt" | sort
