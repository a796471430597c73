#!/usr/bin/env bash
# What the User-Mode Linux guest of the HIL tests costs the host: the host CPU time of all the
# guest's processes (linux.uml: the UML kernel and one host process per guest process) over a
# window of WINDOW_S seconds, as a share of one core, for the daemon and afsd-sim-drive on vcan0 as
# the daemon HIL tests run them (tests/support/daemon_fixture.hpp: 100 Hz loop and SYNC, the plant
# at SCHED_FIFO 70), beside the same with fewer parts, in one run, interleaved, RUNS times each:
#   idle        the guest alone (candump and the load log running, nothing else)
#   plant       afsd-sim-drive alone (not booted: no frames but its own steps)
#   rig         afsd-sim-drive and afsd-feederd, drives enabled and standing
#   rig-nodump  the same without the candump trace
#   baseline    with a second build dir: rig on that build's binaries, its plant at
#               BASELINE_PERIOD_US (default 2000, the fixture's before the plant answered frames as
#               they come), to set a change beside what it changed
# Every system call of a guest process is a ptrace round trip through the host, so this is what a
# busy host must leave the guest (docs/hil.md, "What the guest's CPU goes to"). Medians per case.
#
# Usage: bench/hil-guest-cpu.sh [build dir, default build] [baseline build dir]
# env: RUNS=3, WINDOW_S=20, PERIOD_US (the plant's --period-us, default the fixture's 10000)
# Needs what the hil tests need (scripts/install-deps.sh), as root; nothing else should run.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)

if [ "${1:-}" = --guest ]; then
  # Inside the guest (scripts/uml-run.sh passes AFSD_* variables only).
  bin=$AFSD_BENCH_BIN
  cfg=$AFSD_BENCH_DIR/afsd-feeder.yaml
  case $AFSD_BENCH_CASE in
    rig-nodump) pkill -x candump || true ;;
  esac
  if [ "$AFSD_BENCH_CASE" != idle ]; then
    /usr/bin/chrt -f 70 "$bin/afsd-sim-drive" --interface vcan0 --config "$cfg" \
      --period-us "$AFSD_BENCH_PERIOD_US" > /tmp/sim.out 2> /tmp/sim.err &
  fi
  daemon=
  case $AFSD_BENCH_CASE in
    rig | rig-nodump | baseline)
      sleep 0.3
      "$bin/afsd-feederd" --config "$cfg" > /tmp/daemon.out 2> /tmp/daemon.err &
      daemon=$!
      ;;
  esac
  touch "$AFSD_BENCH_DIR/started"
  # The host measures while the guest waits for it to finish.
  while [ ! -e "$AFSD_BENCH_DIR/measured" ]; do sleep 1; done
  if [ -n "$daemon" ]; then
    grep -q "ready:" /tmp/daemon.err || { echo "the daemon never got ready:" >&2; tail -5 /tmp/daemon.err >&2; exit 1; }
    kill "$daemon"
    wait "$daemon" || true
  fi
  exit 0
fi

BUILD=$(cd "${1:-$ROOT/build}" && pwd)
BASELINE=${2:+$(cd "$2" && pwd)}
BASELINE_PERIOD_US=${BASELINE_PERIOD_US:-2000}
RUNS=${RUNS:-3}
WINDOW_S=${WINDOW_S:-20}
PERIOD_US=${PERIOD_US:-10000}
SETTLE_S=15  # boot, the daemon's start and the drives' enable, before the window opens
for dir in "$BUILD" ${BASELINE:+"$BASELINE"}; do
  for tool in afsd-feederd afsd-sim-drive; do
    [ -x "$dir/bin/$tool" ] || { echo "no $dir/bin/$tool: build first" >&2; exit 1; }
  done
done
work=$(mktemp -d /tmp/hil-guest-cpu.XXXXXX)
trap 'rm -rf "$work"' EXIT

# The HIL fixture's edits of the shipped config (set_guest_config in tests/support/daemon_fixture.hpp).
python3 - "$ROOT/config/afsd-feeder.yaml" "$work/afsd-feeder.yaml" "$work/state" <<'PY'
import sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
c["can"]["interface"] = "vcan0"
c["control"]["loop_rate_hz"] = 100.0
c["canopen"].update(sync_period_us=10000, heartbeat_consumer_timeout_ms=1000,
                    screw_consumer_timeout_ms=1000, traverse_consumer_timeout_ms=1200)
c["dem"] = {"mode": "off"}
c["dds"]["domain_id"] = 231
c["recorder"]["state_dir"] = sys.argv[3]
yaml.safe_dump(c, open(sys.argv[2], "w"))
PY
cp -r "$ROOT/config/powders" "$ROOT/config/fastdds-profile.xml" "$work/"

guest_ticks() {  # utime + stime of every linux.uml process, in clock ticks
  local sum=0 pid stat
  for pid in $(pgrep -x linux.uml); do
    read -r stat < "/proc/$pid/stat" 2> /dev/null || continue
    set -- ${stat#*) }
    sum=$((sum + ${12} + ${13}))
  done
  echo "$sum"
}

measure() {  # CASE -> share of one core, percent
  rm -f "$work/started" "$work/measured"
  local bin=$BUILD/bin period=$PERIOD_US
  [ "$1" = baseline ] && bin=$BASELINE/bin period=$BASELINE_PERIOD_US
  (cd "$work" && AFSD_BENCH_BIN=$bin AFSD_BENCH_DIR=$work AFSD_BENCH_CASE=$1 AFSD_BENCH_PERIOD_US=$period \
    "$ROOT/scripts/uml-run.sh" "$ROOT/bench/hil-guest-cpu.sh" --guest > "$work/$1.log" 2>&1) &
  local guest=$!
  while [ ! -e "$work/started" ]; do
    kill -0 "$guest" 2> /dev/null || { echo "the guest ended early:" >&2; tail -20 "$work/$1.log" >&2; exit 1; }
    sleep 0.5
  done
  sleep "$SETTLE_S"
  local t0 c0 t1 c1
  t0=$(date +%s.%N) c0=$(guest_ticks)
  sleep "$WINDOW_S"
  t1=$(date +%s.%N) c1=$(guest_ticks)
  touch "$work/measured"
  wait "$guest" || { echo "$1: the guest failed:" >&2; head -20 "$work/$1.log" >&2; exit 1; }
  python3 -c "import os,sys; print(f'{(int(sys.argv[2]) - int(sys.argv[1])) / os.sysconf(\"SC_CLK_TCK\") / (float(sys.argv[4]) - float(sys.argv[3])) * 100:.1f}')" \
    "$c0" "$c1" "$t0" "$t1"
}

cases="idle plant rig rig-nodump${BASELINE:+ baseline}"
echo "# machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); plant --period-us $PERIOD_US; $RUNS runs, window $WINDOW_S s"
[ -n "$BASELINE" ] && echo "# baseline: $BASELINE at --period-us $BASELINE_PERIOD_US"
declare -A results
for run in $(seq "$RUNS"); do
  for c in $cases; do
    share=$(measure "$c")
    results[$c]="${results[$c]:-} $share"
    echo "run $run $c: $share % of one core"
  done
done
echo "# medians (host CPU of the guest, % of one core)"
for c in $cases; do
  echo "$c $(printf '%s\n' ${results[$c]} | sort -n | awk '{v[NR]=$1} END {print (NR % 2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}')"
done
