#!/usr/bin/env bash
# Installs exactly the Debian 12 packages afsd-feeder needs to build, test and run.
# Idempotent: when everything is present it only checks and returns (no apt-get update).
set -euo pipefail

packages=(
  # toolchain
  cmake ninja-build g++ pkg-config git clang-format clang-tidy
  # the fuzz targets (docs/fuzzing.md): clang 14 and its libFuzzer and sanitizer runtimes
  clang libclang-rt-14-dev
  # libraries (docs/architecture.md section 9)
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libspdlog-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # test-only (not in debian/control: the package builds no tests): tinyxml2 reads the DEM's ParaView
  # files back; Eclipse Cyclone DDS and its idlc build afsd-cyclone-client (docs/dds-interop.md)
  libtinyxml2-dev cyclonedds-dev cyclonedds-tools
  libsystemd-dev libcli11-dev nlohmann-json3-dev libcairo2-dev
  # afsd-web (docs/web.md): its HTTP server and client, the Prometheus text format; its browser test
  libcpp-httplib-dev prometheus-cpp-dev chromium chromium-driver python3-selenium
  # CAN and hardware-in-the-loop on machines without kernel CAN (docs/hil.md)
  can-utils iproute2 user-mode-linux kmod
  # measurement peers: cyclictest (rt-tests) and LIGGGHTS; systemd-analyze for the unit check
  rt-tests liggghts systemd
  # a one-node Slurm for afsd-dem sweep's test (scripts/slurm-one-node.sh)
  slurmctld slurmd slurm-client munge
  # the Debian package (scripts/build-deb.sh, docs/install.md)
  debhelper dpkg-dev lintian
)

missing=()
for pkg in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
