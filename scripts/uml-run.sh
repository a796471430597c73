#!/usr/bin/env bash
# Runs one command inside User-Mode Linux with real SocketCAN: boots the Debian UML kernel on the
# host's root filesystem (hostfs, so build outputs run as they are), loads can-dev, can, can-raw and
# vcan, creates vcan0, records `candump vcan0` (error frames included) while the command runs,
# powers off and exits with the command's exit code. The command's output comes first, then the
# CAN trace.
#
#   scripts/uml-run.sh COMMAND [ARGS...]
#   scripts/uml-run.sh --systemd BUILD_DIR COMMAND [ARGS...]
#
# With --systemd the guest's PID 1 is systemd, on an overlay of the host's root (writes stay in the
# guest's memory) holding the afsd-feeder package ($AFSD_DEB) or, without it, BUILD_DIR's `cmake
# --install`; COMMAND runs as a unit of its own (scripts/uml-systemd-init.sh, docs/install.md).
#
# For machines and CI runners whose kernel has no AF_CAN (docs/hil.md, "CAN without kernel
# CAN"). Needs the Debian packages user-mode-linux, kmod, iproute2, can-utils and a C compiler
# (scripts/install-deps.sh). CTest uses it as the emulator of the HIL test binaries; listing a
# GoogleTest binary's tests (--gtest_list_tests) needs no CAN and runs directly.
# Environment: AFSD_UML_MEM (default 256M); AFSD_CANDUMP_LINES, trace lines shown (default 400);
# the full trace is kept in hil-logs/ under the working directory, with the guest's load and
# memory every 2 s (scripts/uml-guest-stats.sh; not with --systemd) and its kernel log.
set -euo pipefail

systemd_build=""
if [ "${1:-}" = "--systemd" ]; then
  systemd_build=$(cd "${2:?usage: $0 --systemd BUILD_DIR COMMAND [ARGS...]}" && pwd)
  shift 2
fi
if [ $# -eq 0 ]; then
  echo "usage: $0 [--systemd BUILD_DIR] COMMAND [ARGS...]" >&2
  exit 2
fi
for arg in "$@"; do
  if [ "$arg" = "--gtest_list_tests" ]; then exec "$@"; fi
done

uml=$(command -v linux.uml || true)
if [ -z "$uml" ]; then
  echo "uml-run: linux.uml not found; install user-mode-linux (scripts/install-deps.sh)" >&2
  exit 1
fi
modules_root=/usr/lib/uml/modules
kernel_version=$(ls "$modules_root" 2>/dev/null | sort -V | tail -n 1)
if [ -z "$kernel_version" ]; then
  echo "uml-run: no UML kernel modules under $modules_root; install user-mode-linux" >&2
  exit 1
fi

work=$(mktemp -d /tmp/afsd-uml.XXXXXX)
trap 'rm -rf "$work"' EXIT
log_dir="$PWD/hil-logs"
mkdir -p "$log_dir"
name=run
for arg in "$@"; do
  case "$arg" in --gtest_filter=*) name=${arg#--gtest_filter=} ;; esac
done
name=$(printf '%s' "$name" | tr -c 'A-Za-z0-9_.-' '_')

# The command, quoted, and the environment it should see (the guest starts with an empty one).
{
  echo "#!/bin/bash"
  echo "cd $(printf '%q' "$PWD")"
  env | grep -E '^(GTEST_|AFSD_|HOME=|USER=|LANG=|TMPDIR=)' | sed 's/^/export /; s/=\(.*\)$/="\1"/' || true
  printf 'exec'
  printf ' %q' "$@"
  echo
} > "$work/command.sh"

modules="$modules_root/$kernel_version/kernel"
cat > "$work/init" <<INIT
#!/bin/sh
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mkdir -p /dev/shm
mount -t tmpfs tmpfs /dev/shm
mount -t tmpfs tmpfs /run
for m in drivers/net/can/dev/can-dev net/can/can net/can/can-raw drivers/net/can/vcan; do
  insmod $modules/\$m.ko* >> $work/setup.log 2>&1 || insmod $modules/\$m.ko >> $work/setup.log 2>&1
done
ip link set lo up
ip link add dev vcan0 type vcan >> $work/setup.log 2>&1
ip link set up vcan0 >> $work/setup.log 2>&1
candump -td -a -e vcan0,0:0,#FFFFFFFF > $work/candump.log 2>&1 &
candump_pid=\$!
echo \$candump_pid > $work/candump.pid
sleep 0.2  # let candump bind before the first frame
INIT
if [ -n "$systemd_build" ]; then
  cat >> "$work/init" <<INIT
exec /bin/sh $(printf '%q' "$(cd "$(dirname "$0")" && pwd)/uml-systemd-init.sh") $work $modules \
  $(printf '%q' "$systemd_build") $(printf '%q' "${AFSD_DEB:-}")
INIT
else
  cat >> "$work/init" <<INIT
/bin/bash $(printf '%q' "$(cd "$(dirname "$0")" && pwd)/uml-guest-stats.sh") > $work/guest-stats.log 2>&1 &
/bin/bash $work/command.sh > $work/output.log 2>&1
echo \$? > $work/rc
dmesg > $work/dmesg.log 2>&1
sleep 0.1
kill \$candump_pid
poweroff -f
INIT
fi
chmod +x "$work/init" "$work/command.sh"

# Debian 12's UML sets its guest processes' FP registers with a fixed 2696-byte XSAVE buffer, which a
# host whose XSAVE area is larger (AMX in XCR0: 11008 bytes) refuses with EFAULT, and the guest's init
# dies of SIGSEGV at its first exec. The shim passes those calls on at the host's size; see its header.
xstate_shim="$work/uml-ptrace-xstate.so"
if ! cc -std=c11 -O2 -Wall -Wextra -Werror -shared -fPIC -o "$xstate_shim" \
    "$(dirname "$0")/uml-ptrace-xstate.c" -ldl > "$work/shim-build.log" 2>&1; then
  echo "uml-run: could not build scripts/uml-ptrace-xstate.c (needs a C compiler):" >&2
  cat "$work/shim-build.log" >&2
  exit 1
fi

LD_PRELOAD="$xstate_shim" \
  "$uml" mem="${AFSD_UML_MEM:-$([ -n "$systemd_build" ] && echo 768M || echo 256M)}" rootfstype=hostfs rootflags=/ rw init="$work/init" con=null con0=fd:0,fd:1 \
  < /dev/null > "$work/boot.log" 2>&1 || true

[ -f "$work/output.log" ] && cat "$work/output.log"
if [ ! -f "$work/rc" ]; then
  echo "uml-run: the command did not complete inside User-Mode Linux; kernel log and set-up:" >&2
  tail -n 40 "$work/boot.log" >&2
  [ -f "$work/setup.log" ] && cat "$work/setup.log" >&2
  exit 125
fi
rc=$(cat "$work/rc")
for kept in guest-stats dmesg; do
  if [ -f "$work/$kept.log" ]; then cp "$work/$kept.log" "$log_dir/$kept-$name.log"; fi
done
if [ -f "$work/candump.log" ]; then
  cp "$work/candump.log" "$log_dir/candump-$name.log"
  total=$(wc -l < "$work/candump.log")
  shown=${AFSD_CANDUMP_LINES:-400}
  echo "---- candump vcan0: first $shown of $total frames (full trace: $log_dir/candump-$name.log) ----"
  head -n "$shown" "$work/candump.log"
fi
exit "$rc"
