#!/bin/sh
# Stage one of the systemd guest of `scripts/uml-run.sh --systemd` (docs/install.md, "The service
# under systemd"), run as PID 1 inside User-Mode Linux once uml-run.sh's init has loaded the CAN
# modules and raised vcan0:
#
#   uml-systemd-init.sh WORK MODULES_DIR BUILD_DIR [DEB]
#
# 1. The host's root (hostfs) becomes the read-only lower layer of an overlay whose upper layer is a
#    tmpfs in the guest's memory: installing the package changes nothing on the host. WORK is bound
#    in so the test's output, exit code and logs reach the host.
# 2. In that root: `dpkg -i DEB`, or without DEB `cmake --install BUILD_DIR` plus what the package's
#    maintainer scripts do (systemd-sysusers, systemd-tmpfiles --create). WORK/installed-files lists
#    what was installed.
# 3. The guest's units are only what the test needs: the base targets, journald, the installed
#    afsd-feederd.service as shipped, and the command's unit (WORK/command.sh, output to
#    WORK/output.log; its exit status to WORK/rc, then power-off), in one directory that
#    SYSTEMD_UNIT_PATH names alone. The test adds its own units there (afsd-sim-drive).
# 4. exec systemd as PID 1 in the new root.
#
# Also run as `uml-systemd-init.sh --install WORK BUILD_DIR [DEB]` (step 2, inside the chroot) and
# `uml-systemd-init.sh --finish WORK` (the command unit's ExecStopPost).
set -eu
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin

if [ "$1" = "--install" ]; then
  work=$2 build=$3 deb=${4:-}
  if [ -n "$deb" ]; then
    dpkg -i "$deb"
    dpkg -L afsd-feeder > "$work/installed-files"
  else
    cmake --install "$build"
    cp "$build/install_manifest.txt" "$work/installed-files"
    systemd-sysusers $(grep '/sysusers.d/afsd-feeder.conf$' "$work/installed-files")
    systemd-tmpfiles --create $(grep '/tmpfiles.d/afsd-feeder.conf$' "$work/installed-files")
  fi
  exit 0
fi

if [ "$1" = "--finish" ]; then
  work=$2
  # EXIT_STATUS is the number when the command exited, a signal name when one killed it.
  if [ "${SERVICE_RESULT:-}" = success ] || [ "${EXIT_CODE:-}" = exited ]; then
    echo "${EXIT_STATUS:-125}" > "$work/rc"
  else
    echo 125 > "$work/rc"
    echo "uml-systemd-init: the command ended with ${SERVICE_RESULT:-?} (${EXIT_CODE:-?} ${EXIT_STATUS:-?})" \
      >> "$work/output.log"
  fi
  kill "$(cat "$work/candump.pid")" 2> /dev/null || true
  sleep 0.1
  systemctl poweroff --force --force
fi

work=$1 modules=$2 build=$3 deb=${4:-}
log=$work/setup.log
root=$work/root

insmod "$modules"/fs/overlayfs/overlay.ko* >> "$log" 2>&1
mkdir -p "$work/overlay" "$root"
mount -t tmpfs tmpfs "$work/overlay"
mkdir -p "$work/overlay/upper" "$work/overlay/work"
mount -t overlay overlay -o "lowerdir=/,upperdir=$work/overlay/upper,workdir=$work/overlay/work" "$root"
mkdir -p "$root$work"
mount --bind "$work" "$root$work"
# The host's container marker (Docker): systemd would take the guest for a container and, among
# other things, ignore the kernel command line.
rm -f "$root/.dockerenv"

mount -t proc proc "$root/proc"
if ! chroot "$root" /bin/sh "$0" --install "$work" "$build" "$deb" >> "$log" 2>&1; then
  echo "uml-systemd-init: installing afsd-feeder in the guest failed; see above" >> "$log"
  poweroff -f
fi
umount "$root/proc"

units=/etc/afsd-guest-units
mkdir -p "$root$units"
for u in sysinit.target basic.target sockets.target paths.target timers.target slices.target local-fs.target \
    swap.target network.target multi-user.target shutdown.target umount.target final.target \
    systemd-journald.service systemd-journald.socket systemd-journald-dev-log.socket; do
  cp "$root/lib/systemd/system/$u" "$root$units/"
done
cp "$root$(grep '/afsd-feederd.service$' "$work/installed-files")" "$root$units/"
: > "$work/output.log"  # appended to by the command and by --finish
cat > "$root$units/afsd-guest.target" <<UNIT
[Unit]
Description=The test command and what it needs (scripts/uml-systemd-init.sh)
Requires=afsd-guest-command.service systemd-journald.socket
UNIT
cat > "$root$units/afsd-guest-command.service" <<UNIT
[Unit]
Description=The test command (scripts/uml-run.sh --systemd)
After=systemd-journald.socket systemd-journald.service

[Service]
Type=oneshot
TimeoutStartSec=infinity
Environment=AFSD_GUEST_UNIT_DIR=$units AFSD_GUEST_INSTALLED_FILES=$work/installed-files
ExecStart=/bin/bash $work/command.sh
StandardOutput=append:$work/output.log
StandardError=inherit
ExecStopPost=/bin/sh $0 --finish $work
UNIT

umount /sys /proc
cd "$root"
mount --move . /
export SYSTEMD_UNIT_PATH=$units
exec chroot . /lib/systemd/systemd --unit=afsd-guest.target
