#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz (docs/fuzzing.md), each from its committed seeds
# (tests/fuzz/corpus/<target>/ and the shipped files tests/fuzz/shipped-seeds names, copied: the
# seeds are never changed), and prints per target the
# executions, coverage (cov: and ft: of libFuzzer's final line), corpus size and what it found.
# Usage: bench/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default 300 s, every target)
# Environment: AFSD_FUZZ_BUILD (default build-fuzz, from `cmake --preset fuzz && cmake --build
# --preset fuzz`), AFSD_FUZZ_JOBS targets at once (default 2), AFSD_FUZZ_OUT (default out/fuzz:
# per target its log, grown corpus and any crash-/timeout-/oom-/leak- input), AFSD_FUZZ_NICE
# (default 10). Exits 1 when any target found something; reproduce with `BIN INPUT`.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-300}
shift || true
build=${AFSD_FUZZ_BUILD:-build-fuzz}
jobs=${AFSD_FUZZ_JOBS:-2}
out=${AFSD_FUZZ_OUT:-out/fuzz}
niceness=${AFSD_FUZZ_NICE:-10}

if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for dir in tests/fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
fi
for t in "${targets[@]}"; do
  [ -x "$build/bin/$t" ] || { echo "fuzz.sh: $build/bin/$t missing: cmake --preset fuzz && cmake --build --preset fuzz" >&2; exit 2; }
  [ -d "tests/fuzz/corpus/$t" ] || { echo "fuzz.sh: no seeds in tests/fuzz/corpus/$t" >&2; exit 2; }
done

run_one() {
  local t=$1 dir="$out/$1"
  rm -rf "$dir"
  mkdir -p "$dir/corpus"
  cp -r "tests/fuzz/corpus/$t/." "$dir/corpus/"
  # Shipped files named in tests/fuzz/shipped-seeds join the seeds.
  awk -v t="$t" '$1 == t { print $2 }' tests/fuzz/shipped-seeds | while read -r file; do
    cp "$file" "$dir/corpus/shipped-$(basename "$file")"
  done
  # -timeout: an input that takes 10 s is a hang; -rss_limit_mb: one that needs 2 GiB is a finding.
  nice -n "$niceness" "$build/bin/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$dir/" "$dir/corpus" >"$dir/log" 2>&1 || true
}

start=$(date +%s)
running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n
    running=$((running - 1))
  fi
  run_one "$t" &
  running=$((running + 1))
done
wait

found=0
printf '%-22s %12s %8s %8s %16s  %s\n' target executions cov ft corpus found
for t in "${targets[@]}"; do
  dir="$out/$t"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)
  # The last status line (#N ... cov: C ft: F corp: ...): DONE at the end of a clean run.
  status=$(grep -E '^#[0-9]+.*cov: [0-9]+ ft: [0-9]+' "$dir/log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$status")
  files=$(find "$dir/corpus" -type f | wc -l)
  bytes=$(du -sb "$dir/corpus" | cut -f1)
  artifacts=$(find "$dir" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'leak-*' -o -name 'slow-unit-*' \) -printf '%f ' | sed 's/ $//')
  if [ -n "$artifacts" ]; then
    found=1
  elif ! grep -q '^Done [0-9]* runs' "$dir/log"; then
    artifacts="did not finish: see $dir/log"
    found=1
  fi
  printf '%-22s %12s %8s %8s %16s  %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$files/${bytes}b" "${artifacts:-none}"
done
echo "fuzz.sh: ${#targets[@]} targets, $seconds s each, $jobs at once: $(( $(date +%s) - start )) s; logs in $out/"
exit "$found"
