#!/usr/bin/env bash
# Median CPU cost of one CANopen master cycle for two drives against the bare in-process bus moving
# the same frames, same process, same run.
# Usage: bench/run-can-bench.sh [build-dir]   (default: build)
set -euo pipefail
build=${1:-build}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
# Repetitions of the two benchmarks interleave in random order, so load that comes and goes on a
# shared machine hits both alike; CPU time leaves out time the process spent preempted.
"$build/bin/bench_master_cycle" --benchmark_repetitions=30 --benchmark_enable_random_interleaving=true \
  --benchmark_min_time=0.05 --benchmark_report_aggregates_only=true --benchmark_format=json >"$out"
python3 - "$out" <<'PY'
import json, sys
runs = {b["run_name"]: b["cpu_time"] for b in json.load(open(sys.argv[1]))["benchmarks"]
        if b.get("aggregate_name") == "median"}
base = runs["BM_BaselineBareBusSameFrames"]
for name, ns in runs.items():
    print(f"{name:32s} median CPU {ns:9.1f} ns   {ns / base:5.2f} x bare bus")
PY
