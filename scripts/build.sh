#!/usr/bin/env bash
# Configures and builds DenseReward into build/ (or $BUILD_DIR), using ccache when present.
# Extra arguments go to the CMake configure step, e.g. scripts/build.sh -DDENSEREWARD_SANITIZE=ON
# $BUILD_TARGETS (space-separated) builds only those targets. $BUILD_TYPE defaults to Release at
# -O2 (RelWithDebInfo's code without its debug information, which costs about 40% more compile
# time on the core, measured on one batch of it); BUILD_TYPE=RelWithDebInfo for symbols.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build}"
jobs="${JOBS:-$(nproc)}"
# ccache keys on paths relative to the checkout and ignores the build directory's own path, so a
# fresh clone elsewhere (CI's) and every build directory of the same flags share one cache.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" \
  "-DCMAKE_C_FLAGS_RELEASE=-O2 -DNDEBUG" "$@"
cmake --build "$build_dir" -j "$jobs" ${BUILD_TARGETS:+--target $BUILD_TARGETS}
