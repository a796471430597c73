#!/usr/bin/env bash
# Do the HIL tests race the guest? The whole hil suite (`ctest -L hil`: User-Mode Linux, vcan,
# afsd-sim-drive as its own process) RUNS times in a row while a busy loop holds one host core, the
# way a loaded rig PC or a shared CI machine does. A test that waits a fixed time instead of for a
# state or an acknowledgement fails here now and then; one that waits for states passes every run.
# Per run: passed or failed, the failed tests, the wall time; exit 1 when any run failed.
#
# Usage: bench/hil-busy.sh [build dir, default build]
# env: RUNS=3, BUSY_CPU=(last core; the core the busy loop is pinned to), WORK=(temp dir; keeps the
#      ctest logs)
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
stop_busy() { [ -n "$busy" ] && { kill "$busy" 2> /dev/null || true; wait "$busy" 2> /dev/null || true; }; }
trap stop_busy EXIT
# A plain busy loop at normal priority on one core: it competes with the guest and the tests there
# exactly as another program would.
taskset -c "$BUSY_CPU" sh -c 'while :; do :; done' &
busy=$!

echo "# machine: $(nproc) cores, busy loop on core $BUSY_CPU (pid $busy), load $(cut -d' ' -f1-3 /proc/loadavg)"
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
