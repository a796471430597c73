#!/usr/bin/env bash
# Builds the Debian package (debian/, docs/install.md) from this checkout and checks it with lintian:
# out/afsd-feeder_VERSION_ARCH.deb, with its .buildinfo and .changes. Fails on any lintian error;
# warnings are printed (docs/install.md lists the ones kept and why).
#
#   scripts/build-deb.sh
#
# The package builds only what it ships (no tests, no benchmarks), in obj-<triplet>/. Set
# CMAKE_CXX_COMPILER_LAUNCHER=ccache (and CMAKE_C_COMPILER_LAUNCHER) to build it through ccache.
# Needs debhelper, dpkg-dev and lintian (scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

version=$(dpkg-parsechangelog -S Version)
arch=$(dpkg-architecture -q DEB_HOST_ARCH)
# dpkg-buildpackage writes its results beside the source tree; they are moved to out/.
parent=$(cd .. && pwd)
rm -f "$parent/afsd-feeder_${version}_${arch}".{deb,buildinfo,changes}

dpkg-buildpackage -b -us -uc
mkdir -p out
for f in deb buildinfo changes; do
  mv -f "$parent/afsd-feeder_${version}_${arch}.$f" out/
done
echo "build-deb: out/afsd-feeder_${version}_${arch}.deb"

lintian --fail-on error --display-info --tag-display-limit 0 "out/afsd-feeder_${version}_${arch}.deb"
echo "build-deb: lintian passed (no errors)"
