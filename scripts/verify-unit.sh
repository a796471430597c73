#!/usr/bin/env bash
# Checks config/afsd-feederd.service.in with systemd-analyze verify against the built daemon (ExecStart
# pointed at it, the config at the source tree's). systemd-analyze exits 0 on many problems and only prints them, so any output fails.
# Usage: scripts/verify-unit.sh BUILD_BIN_DIR
set -euo pipefail
bin=${1:?usage: verify-unit.sh BUILD_BIN_DIR}
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -e "s|@CMAKE_INSTALL_FULL_BINDIR@|$bin|" -e "s|@AFSD_INSTALLED_CONFIG_DIR@|$here/config|" \
  -e "s|@AFSD_FULL_DOC_DIR@|$here|" "$here/config/afsd-feederd.service.in" >"$work/afsd-feederd.service"
if ! out=$(systemd-analyze verify "$work/afsd-feederd.service" 2>&1); then
  echo "$out"
  exit 1
fi
if [ -n "$out" ]; then
  echo "$out"
  exit 1
fi
echo "afsd-feederd.service: systemd-analyze verify clean"
