#!/usr/bin/env bash
# Configures and builds DenseReward into build/ (or $BUILD_DIR), using ccache when present.
# Extra arguments go to the CMake configure step, e.g. scripts/build.sh -DDENSEREWARD_SANITIZE=ON
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build}"
jobs="${JOBS:-$(nproc)}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}" "$@"
cmake --build "$build_dir" -j "$jobs" ${BUILD_TARGETS:+--target $BUILD_TARGETS}
