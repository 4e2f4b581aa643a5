#!/usr/bin/env bash
# The test suite: installs what is needed, builds, runs the tests with ctest (all but two, below); `pip install .`
# into a fresh virtual environment (tests/python/pip_install_test.sh); then the suite
# again under AddressSanitizer + UndefinedBehaviorSanitizer, the worker pool and the reward
# service under ThreadSanitizer (scripts/sanitizers.sh), and every fuzz harness for 30 s
# (scripts/fuzz.sh, clang + libFuzzer).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh --test
bash scripts/build.sh
# The third-party readers' virtual environment (robomimic and torch; cached in ~/.cache/densereward),
# made before ctest so that its first download is not inside a test's time limit.
bash scripts/python_env.sh > /dev/null
# Simbody's smooth and collision episodes are the two longest tests (8.5 and 7 minutes on 2 cores:
# its integrator takes tiny steps while the hand jitters or presses into the table); they are left
# to `ctest` in build/ so that the test command fits its hour. Its other modes run here.
(cd build && ctest --output-on-failure -j "$(nproc)" \
  -E "FailureModes\.(SmoothIsJitteryCompletesAndIsTheScaledSuccessCurve|CollisionHitsTheSceneAndPeaksAtTheCollision)/simbody")

echo "== pip install . in a fresh virtual environment, used from outside the tree =="
bash tests/python/pip_install_test.sh
echo "== the test suite under ASan+UBSan =="
bash scripts/sanitizers.sh asan
echo "== the worker pool and the service under TSan =="
bash scripts/sanitizers.sh tsan
echo "== fuzzing, 30 s per harness =="
FUZZ_SECONDS=30 bash scripts/fuzz.sh
