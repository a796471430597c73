#!/usr/bin/env bash
# Builds the Debian package (debian/, docs/install.md) from this checkout and checks it with lintian:
# out/afsd-feeder_VERSION_ARCH.deb, with its .buildinfo and .changes. Fails on any lintian error;
# warnings are printed (docs/install.md lists the ones kept and why).
#
#   scripts/build-deb.sh                    # builds what it ships, in obj-<triplet>/
#   scripts/build-deb.sh --from-build DIR   # packages DIR, a tree configured with
#                                           # -DCMAKE_INSTALL_PREFIX=/usr and built (CI's release build)
#
# The package's own build makes only what it ships (no tests, no benchmarks). Set
# CMAKE_CXX_COMPILER_LAUNCHER=ccache (and CMAKE_C_COMPILER_LAUNCHER) to build it through ccache.
# Needs debhelper, dpkg-dev and lintian (scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

unset AFSD_PREBUILT_DIR
case $# in
  0) ;;
  2)
    [ "$1" = --from-build ] || { echo "build-deb: unknown argument '$1'; usage: $0 [--from-build DIR]" >&2; exit 2; }
    [ -f "$2/CMakeCache.txt" ] || { echo "build-deb: --from-build: '$2' is no configured build tree (no CMakeCache.txt)" >&2; exit 2; }
    grep -qx 'CMAKE_INSTALL_PREFIX:PATH=/usr' "$2/CMakeCache.txt" || {
      echo "build-deb: --from-build: '$2' has CMAKE_INSTALL_PREFIX $(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$2/CMakeCache.txt");" \
        "the package needs /usr (configure it with -DCMAKE_INSTALL_PREFIX=/usr)" >&2
      exit 2
    }
    export AFSD_PREBUILT_DIR
    AFSD_PREBUILT_DIR=$(cd "$2" && pwd)
    ;;
  *) echo "build-deb: usage: $0 [--from-build DIR]" >&2; exit 2 ;;
esac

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
