#!/usr/bin/env bash
# The test suite: installs what is needed, builds, runs every test with ctest; then the suite
# again under AddressSanitizer + UndefinedBehaviorSanitizer, the worker pool and the reward
# service under ThreadSanitizer (scripts/sanitizers.sh), and every fuzz harness for 30 s
# (scripts/fuzz.sh, clang + libFuzzer).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh --test
bash scripts/build.sh
(cd build && ctest --output-on-failure -j "$(nproc)")

echo "== the test suite under ASan+UBSan =="
bash scripts/sanitizers.sh asan
echo "== the worker pool and the service under TSan =="
bash scripts/sanitizers.sh tsan
echo "== fuzzing, 30 s per harness =="
FUZZ_SECONDS=30 bash scripts/fuzz.sh
