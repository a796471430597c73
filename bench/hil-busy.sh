#!/usr/bin/env bash
# Do the HIL tests race the guest? The whole hil suite (`ctest -L hil`: User-Mode Linux, vcan,
# afsd-sim-drive as its own process) RUNS times in a row while a busy loop holds one host core, the
# way a loaded rig PC or a shared CI machine does. A test that waits a fixed time instead of for a
# state or an acknowledgement fails here now and then; one that waits for states passes every run.
# Per run: passed or failed, the failed tests, the wall time; exit 1 when any run failed.
#
# Usage: bench/hil-busy.sh [build dir, default build]
# env: RUNS=3, BUSY_CPU=(last core; the core the busy loop is pinned to), WORK=(temp dir; keeps the
#      ctest logs), LOAD_PGID=(a running job's process group, e.g. a DEM sweep: it is the load instead
#      of the busy loop, moved onto BUSY_CPU at nice 0 for the runs and given back its CPUs and nice
#      value after, so its work goes on and is not lost)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
RUNS=${RUNS:-3}
BUSY_CPU=${BUSY_CPU:-$(($(nproc) - 1))}
WORK=${WORK:-$(mktemp -d /tmp/hil-busy.XXXXXX)}
[ -f "$BUILD/CTestTestfile.cmake" ] || { echo "no $BUILD/CTestTestfile.cmake: configure and build first" >&2; exit 1; }
command -v taskset > /dev/null || { echo "taskset (util-linux) is missing" >&2; exit 1; }
mkdir -p "$WORK"

busy=
load_cpus=
load_nice=
# Moves every process of group $LOAD_PGID (also those it started since) to CPUs $1 at nice $2.
place_load() {
  local pid
  for pid in $(pgrep -g "$LOAD_PGID"); do
    taskset -a -pc "$1" "$pid" > /dev/null 2>&1 || true
    renice -n "$2" -p "$pid" > /dev/null 2>&1 || true
  done
}
stop_busy() {
  [ -n "$busy" ] && { kill "$busy" 2> /dev/null || true; wait "$busy" 2> /dev/null || true; }
  [ -n "$load_cpus" ] && place_load "$load_cpus" "$load_nice"
}
trap stop_busy EXIT
if [ -n "${LOAD_PGID:-}" ]; then
  leader=$(pgrep -g "$LOAD_PGID" | head -n1)
  [ -n "$leader" ] || { echo "no process in group $LOAD_PGID" >&2; exit 1; }
  load_cpus=$(taskset -pc "$leader" | sed 's/.*: //')
  load_nice=$(ps -o ni= -p "$leader" | tr -d ' ')
  place_load "$BUSY_CPU" 0
  what="process group $LOAD_PGID ($(pgrep -g "$LOAD_PGID" | wc -l) processes, were on CPUs $load_cpus at nice $load_nice) at nice 0"
else
  # A plain busy loop at normal priority on one core: it competes with the guest and the tests
  # there exactly as another program would.
  taskset -c "$BUSY_CPU" sh -c 'while :; do :; done' &
  busy=$!
  what="busy loop (pid $busy)"
fi

echo "# machine: $(nproc) cores, $what on core $BUSY_CPU, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# $RUNS runs of ctest -L hil in $BUILD; logs in $WORK"
printf '%-4s %-6s %8s %6s  %s\n' run result wall_s tests failed
failed_runs=0
for run in $(seq "$RUNS"); do
  log=$WORK/run$run.log
  t0=$(date +%s.%N)
  rc=0
  [ -n "$load_cpus" ] && place_load "$BUSY_CPU" 0  # a process the job started since
  ctest --test-dir "$BUILD" -L hil --output-on-failure > "$log" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  total=$(grep -o 'tests passed, [0-9]* tests failed out of [0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  failed=$(sed -n '/The following tests FAILED:/,$p' "$log" | grep -o '[[:alnum:]_.]*\.[[:alnum:]_]* (Failed\|[[:alnum:]_.]*\.[[:alnum:]_]* (Timeout' |
    sed 's/ (.*//' | xargs || true)
  result=pass
  if [ "$rc" -ne 0 ]; then result=FAIL; failed_runs=$((failed_runs + 1)); fi
  printf '%-4s %-6s %8.1f %6s  %s\n' "$run" "$result" "$(echo "$t1 - $t0" | bc -l)" "$total" "${failed:--}"
done
echo "# $((RUNS - failed_runs)) of $RUNS runs passed"
[ "$failed_runs" -eq 0 ]
