#!/bin/bash
# clang-tidy (.clang-tidy at the root) on the C++ sources a branch changes against a base ref.
#
#   scripts/clang-tidy-changed.sh [BASE_REF] [BUILD_DIR]     (defaults: main, build)
#
# Needs BUILD_DIR/compile_commands.json (CMakeLists.txt sets CMAKE_EXPORT_COMPILE_COMMANDS: run
# `cmake --preset release` first) and Debian's clang-tidy. A changed header is checked through the
# sources of compile_commands.json that include it by name. The compile commands are GCC's: flags
# and pragmas clang does not know are not reported. Exit 0 when clang-tidy reports nothing, 1 when it
# reports a warning or cannot analyse a file (clang 14 refuses GCC's target_clones multiversioning,
# used in models/dem/engine.cpp), 2 on bad use.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BASE=${1:-main}
BUILD=${2:-$ROOT/build}
DB="$BUILD/compile_commands.json"
cd "$ROOT"
command -v clang-tidy > /dev/null || { echo "no clang-tidy on PATH (Debian package clang-tidy)" >&2; exit 2; }
[ -f "$DB" ] || { echo "no $DB: run cmake --preset release first" >&2; exit 2; }
git rev-parse --verify --quiet "$BASE^{commit}" > /dev/null || { echo "unknown base ref '$BASE'" >&2; exit 2; }

mapfile -t changed < <(git diff --name-only --diff-filter=d "$(git merge-base "$BASE" HEAD)" -- '*.cpp' '*.hpp')
if [ "${#changed[@]}" -eq 0 ]; then
  echo "no C++ files changed against $BASE"
  exit 0
fi

# The translation units to check: the changed sources in the database, and for each changed header
# the sources in the database that include it.
mapfile -t in_db < <(python3 -c 'import json, os, sys
for e in json.load(open(sys.argv[1])):
    print(os.path.relpath(os.path.join(e["directory"], e["file"]), sys.argv[2]))' "$DB" "$ROOT" | sort -u)
declare -A units=()
for f in "${changed[@]}"; do
  case "$f" in
    *.cpp)
      if printf '%s\n' "${in_db[@]}" | grep -qxF "$f"; then units[$f]=1; else echo "# $f: not in $DB, skipped"; fi ;;
    *.hpp)
      for src in $(grep -lF "#include \"$f\"" "${in_db[@]}" 2>/dev/null || true); do units[$src]=1; done ;;
  esac
done
if [ "${#units[@]}" -eq 0 ]; then
  echo "no translation unit in $DB covers the changed files"
  exit 0
fi

echo "# clang-tidy on ${#units[@]} translation unit(s) changed against $BASE"
status=0
for src in $(printf '%s\n' "${!units[@]}" | sort); do
  echo "## $src"
  # Diagnostics go to stdout; with --quiet nothing else does. A file clang cannot parse fails too.
  if output=$(clang-tidy -p "$BUILD" --quiet --extra-arg=-Wno-unknown-warning-option \
                --extra-arg=-Wno-unknown-pragmas "$src" 2> /dev/null) && [ -z "$output" ]; then
    echo "   clean"
  else
    printf '%s\n' "$output"
    status=1
  fi
done
exit $status
