#!/usr/bin/env bash
# Wake-up latency of the daemon's real-time loop against cyclictest (rt-tests), same machine, same
# run, same period, same priority, one after the other. The daemon runs in simulation mode with DDS
# publishing active (an afsd-monitor subscribes to everything) and reports its latency statistics in
# the loop_health topic; cyclictest writes a histogram. Prints p99 and max of both and the ratios.
#
# Usage: bench/loop-vs-cyclictest.sh [seconds per run, default 60] [build dir, default build]
# MODE=sequential (default): cyclictest runs alone after the daemon. MODE=concurrent: cyclictest runs
# beside the daemon, so both see the same DDS, simulation and monitor load.
# Run as root (or with RT limits) so both get SCHED_FIFO.
set -euo pipefail
seconds=${1:-60}
build=${2:-build}
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

rate_hz=500
period_us=$((1000000 / rate_hz))
priority=80
domain=$((150 + RANDOM % 50))
sed -e "s/^  domain_id: 0 /  domain_id: $domain /" "$here/config/afsd-feeder.yaml" >"$work/afsd-feeder.yaml"
cp -r "$here/config/powders" "$here/config/fastdds-profile.xml" "$work/"

mode=${MODE:-sequential}
run_cyclictest() {
  cyclictest --quiet --mlockall --priority=$priority --interval=$period_us --duration="${seconds}s" \
    --histogram=20000 --histfile="$work/cyclictest.hist" >/dev/null
}
echo "afsd-feederd: ${seconds} s at ${rate_hz} Hz, SCHED_FIFO ${priority}, DDS domain ${domain}, monitor attached"
echo "cyclictest: ${seconds} s at ${period_us} us, SCHED_FIFO ${priority}, ${mode}"
"$build/bin/afsd-monitor" --config "$work/afsd-feeder.yaml" --json --duration-s $((seconds + 8)) >"$work/monitor.jsonl" 2>/dev/null &
monitor=$!
if [ "$mode" = concurrent ]; then
  (sleep 2; run_cyclictest) &
  cyclic=$!
fi
"$build/bin/afsd-feederd" --config "$work/afsd-feeder.yaml" --duration-s "$seconds" 2>"$work/daemon.log"
wait "$monitor" || true
if [ "$mode" = concurrent ]; then wait "$cyclic"; else run_cyclictest; fi

python3 - "$work/monitor.jsonl" "$work/cyclictest.hist" <<'PY'
import json, sys
health = [json.loads(l) for l in open(sys.argv[1]) if '"topic":"loop_health"' in l]
if not health:
    sys.exit("no loop_health sample seen from the daemon")
h = health[-1]
counts, overflow_max = [], 0.0
for line in open(sys.argv[2]):
    if line.startswith("#"):
        if "Max Latencies" in line:
            overflow_max = float(line.split(":")[1].split()[0])
        continue
    parts = line.split()
    if len(parts) >= 2:
        counts.append((int(parts[0]), int(parts[1])))
total = sum(c for _, c in counts)
seen, p99 = 0, None
for us, c in counts:
    seen += c
    if p99 is None and seen >= 0.99 * total:
        p99 = us + 1  # bin upper edge, as the daemon reports it
ct_max = overflow_max or max(us for us, c in counts if c)
print(f"{'':14s} {'p99 us':>8s} {'max us':>9s} {'cycles':>9s} {'overruns':>9s}")
print(f"{'afsd-feederd':14s} {h['wake_latency_p99_us']:8.1f} {h['wake_latency_max_us']:9.1f} {h['cycles']:9d} {h['overruns']:9d}")
print(f"{'cyclictest':14s} {p99:8.1f} {ct_max:9.1f} {total:9d}")
print(f"ratio p99 {h['wake_latency_p99_us'] / p99:.2f}x, max {h['wake_latency_max_us'] / ct_max:.2f}x "
      f"(daemon / cyclictest; sched {h['sched_policy']} {h['sched_priority']}, memory locked {h['memory_locked']})")
PY
