#!/bin/bash
# Settled-bed DEM benchmark, side by side on this machine in one run: LIGGGHTS 3.8 on
# bench/liggghts/in.settled-bed, LAMMPS on bench/lammps/in.settled-bed (when `lmp` is installed:
# Debian package lammps) and `afsd-dem bench settled-bed` on the same case.
#
#   bench/dem-vs-liggghts.sh [BUILD_DIR]        (default build-dem; needs bin/afsd-dem built Release)
#   env: REPEAT=3 (timed runs of ours per thread count), PARTICLES=10000, SETTLE=150000, STEPS=20000,
#        DECK=bench/liggghts/in.settled-bed, LIGGGHTS=/usr/bin/liggghts,
#        LAMMPS_DECK=bench/lammps/in.settled-bed, LAMMPS=lmp (skipped with a message when absent),
#        WORK=(temp dir),
#        SETTLED=(a settled-bed checkpoint of an earlier run: skips our pour, saving minutes)
#
# LIGGGHTS (and LAMMPS) pour, settle and time the bed once (the "Loop time" of the last run). Ours pours and
# settles once (that run is timed too, exactly as the deck), checkpoints the settled bed, then times
# REPEAT runs each at 1 and 2 threads from it, interleaved so both see the same machine load.
# Reports medians. On a machine shared with other work the figures move; repeat and compare medians.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build-dem}
REPEAT=${REPEAT:-3}
PARTICLES=${PARTICLES:-10000}
SETTLE=${SETTLE:-150000}
STEPS=${STEPS:-20000}
DECK=${DECK:-$ROOT/bench/liggghts/in.settled-bed}
LIGGGHTS=${LIGGGHTS:-/usr/bin/liggghts}
LAMMPS_DECK=${LAMMPS_DECK:-$ROOT/bench/lammps/in.settled-bed}
LAMMPS=${LAMMPS:-lmp}
DEM="$BUILD/bin/afsd-dem"
WORK=${WORK:-$(mktemp -d /tmp/dem-vs-liggghts.XXXXXX)}
mkdir -p "$WORK"
[ -x "$DEM" ] || { echo "no $DEM: build the afsd-dem target first" >&2; exit 1; }
[ -f "$DECK" ] || { echo "no LIGGGHTS deck at $DECK" >&2; exit 1; }
[ -f "$LAMMPS_DECK" ] || { echo "no LAMMPS deck at $LAMMPS_DECK" >&2; exit 1; }
if command -v "$LAMMPS" > /dev/null; then
  have_lammps=1
else
  have_lammps=0
  echo "# LAMMPS: no '$LAMMPS' on PATH (Debian package lammps): skipping its run"
fi

field() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"; }
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
max_rss_kb() { awk -F': ' '/Maximum resident set size/ {print $2}' "$1"; }

echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# work dir: $WORK"

if [ -n "${SETTLED:-}" ]; then
  echo "# afsd-dem: settled bed from $SETTLED, $STEPS timed steps (1 thread)"
  cp "$SETTLED" "$WORK/settled.ckpt"
  /usr/bin/time -v "$DEM" bench settled-bed --particles "$PARTICLES" --steps "$STEPS" --threads 1 --json \
    --load-settled "$WORK/settled.ckpt" > "$WORK/ours-full.json" 2> "$WORK/ours-full.time"
else
  echo "# afsd-dem: pour + settle $SETTLE steps, then $STEPS timed steps (1 thread), checkpoint"
  /usr/bin/time -v "$DEM" bench settled-bed --particles "$PARTICLES" --settle-steps "$SETTLE" --steps "$STEPS" \
    --threads 1 --json --save-settled "$WORK/settled.ckpt" > "$WORK/ours-full.json" 2> "$WORK/ours-full.time"
fi
ours_full=$(field "$WORK/ours-full.json" particle_steps_per_s)

declare -a ours1 ours2
for r in $(seq 1 "$REPEAT"); do
  for t in 1 2; do
    "$DEM" bench settled-bed --particles "$PARTICLES" --steps "$STEPS" --threads "$t" --json \
      --load-settled "$WORK/settled.ckpt" > "$WORK/ours-t$t-r$r.json"
    rate=$(field "$WORK/ours-t$t-r$r.json" particle_steps_per_s)
    if [ "$t" = 1 ]; then ours1+=("$rate"); else ours2+=("$rate"); fi
    echo "#   run $r, $t thread(s): $rate particle-steps/s"
  done
  if [ "$r" = 1 ]; then
    echo "# LIGGGHTS: pour + settle $SETTLE steps, then $STEPS timed steps"
    (cd "$WORK" && /usr/bin/time -v "$LIGGGHTS" -var nsettle "$SETTLE" -var nbench "$STEPS" -in "$DECK" \
      -log "$WORK/liggghts.log" > "$WORK/liggghts.out" 2> "$WORK/liggghts.time")
  fi
  if [ "$r" = 1 ] && [ "$have_lammps" = 1 ]; then
    echo "# LAMMPS: fall + settle $SETTLE steps, then $STEPS timed steps"
    (cd "$WORK" && /usr/bin/time -v "$LAMMPS" -var nsettle "$SETTLE" -var nbench "$STEPS" -in "$LAMMPS_DECK" \
      -log "$WORK/lammps.log" > "$WORK/lammps.out" 2> "$WORK/lammps.time")
  fi
done

# particle-steps/s of the last "Loop time of T on P procs for N steps with A atoms" line of a log.
loop_rate() {
  local loop
  loop=$(grep 'Loop time of' "$1" | tail -1)
  python3 -c "import sys; f = sys.argv[1].split(); print(float(f[11]) * float(f[8]) / float(f[3]))" "$loop"
}
lig=$(loop_rate "$WORK/liggghts.log")
o1=$(median "${ours1[@]}")
o2=$(median "${ours2[@]}")
mem_ours=$(field "$WORK/ours-full.json" memory_bytes_per_particle)
rss_ours=$(max_rss_kb "$WORK/ours-full.time")
rss_lig=$(max_rss_kb "$WORK/liggghts.time")

echo
echo "settled bed, $PARTICLES particles, $STEPS timed steps (particle-steps/s)"
printf '  %-36s %12.4g\n' "LIGGGHTS 3.8, 1 thread" "$lig"
if [ "$have_lammps" = 1 ]; then
  lmp=$(loop_rate "$WORK/lammps.log")
  printf '  %-36s %12.4g\n' "LAMMPS, 1 process" "$lmp"
fi
printf '  %-36s %12.4g\n' "afsd-dem, 1 thread (first run)" "$ours_full"
printf '  %-36s %12.4g   (median of %s)\n' "afsd-dem, 1 thread" "$o1" "$REPEAT"
printf '  %-36s %12.4g   (median of %s)\n' "afsd-dem, 2 threads" "$o2" "$REPEAT"
printf '  %-36s %12.2f\n' "ratio afsd-dem 1 thread / LIGGGHTS" "$(python3 -c "print($o1 / $lig)")"
if [ "$have_lammps" = 1 ]; then
  printf '  %-36s %12.2f   (target >= 3)\n' "ratio afsd-dem 1 thread / LAMMPS" "$(python3 -c "print($o1 / $lmp)")"
fi
printf '  %-36s %12.2f   (target >= 1.9)\n' "speed-up afsd-dem 2 / 1 threads" "$(python3 -c "print($o2 / $o1)")"
echo "bed: packing fraction $(field "$WORK/ours-full.json" packing_fraction), mean coordination $(field "$WORK/ours-full.json" mean_coordination)"
echo "memory: afsd-dem $mem_ours B/particle in engine storage, max RSS $rss_ours kB; LIGGGHTS max RSS $rss_lig kB"
if [ "$have_lammps" = 1 ]; then echo "memory: LAMMPS max RSS $(max_rss_kb "$WORK/lammps.time") kB"; fi
