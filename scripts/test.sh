#!/usr/bin/env bash
# The test suite: installs what is needed, builds, runs every test with ctest, then rebuilds the
# loader and config tests with AddressSanitizer + UndefinedBehaviorSanitizer and runs them again.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh --test
bash scripts/build.sh
(cd build && ctest --output-on-failure -j "$(nproc)")

echo "== loader and config tests under ASan+UBSan =="
BUILD_DIR=build-asan BUILD_TYPE=Debug BUILD_TARGETS="plugin_registry_test pipeline_config_test" \
  bash scripts/build.sh -DDENSEREWARD_SANITIZE=ON
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --output-on-failure -j "$(nproc)" -L "loader|config")
