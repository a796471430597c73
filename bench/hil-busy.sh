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
load_pids=()
load_state=()  # "pid cpus nice" to give back
stop_busy() {
  [ -n "$busy" ] && { kill "$busy" 2> /dev/null || true; wait "$busy" 2> /dev/null || true; }
  for entry in "${load_state[@]}"; do
    read -r pid cpus nice <<< "$entry"
    taskset -a -pc "$cpus" "$pid" > /dev/null 2>&1 || true
    renice -n "$nice" -p "$pid" > /dev/null 2>&1 || true
  done
}
trap stop_busy EXIT
if [ -n "${LOAD_PGID:-}" ]; then
  mapfile -t load_pids < <(pgrep -g "$LOAD_PGID")
  [ ${#load_pids[@]} -gt 0 ] || { echo "no process in group $LOAD_PGID" >&2; exit 1; }
  for pid in "${load_pids[@]}"; do
    load_state+=("$pid $(taskset -pc "$pid" | sed 's/.*: //') $(ps -o ni= -p "$pid" | tr -d ' ')")
    taskset -a -pc "$BUSY_CPU" "$pid" > /dev/null
    renice -n 0 -p "$pid" > /dev/null
  done
  what="process group $LOAD_PGID (${#load_pids[@]} processes) at nice 0"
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
