#!/usr/bin/env bash
# Median cost of one feeder model evaluation against one clock_gettime, same process, same run.
# Usage: bench/run-model-bench.sh [build-dir]   (default: build)
set -euo pipefail
build=${1:-build}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$build/bin/bench_feeder_model" --benchmark_repetitions=15 --benchmark_report_aggregates_only=true \
  --benchmark_format=json >"$out"
python3 - "$out" <<'PY'
import json, sys
runs = {b["run_name"]: b["real_time"] for b in json.load(open(sys.argv[1]))["benchmarks"]
        if b.get("aggregate_name") == "median"}
base = runs["BM_BaselineClockGettime"]
for name, ns in runs.items():
    print(f"{name:48s} median {ns:8.2f} ns   {ns / base:5.2f} x clock_gettime")
PY
