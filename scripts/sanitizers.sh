#!/usr/bin/env bash
# The test suite under sanitizers, as CI runs it:
#   asan        every test in build-asan/ (clang: ASan + UBSan, and libFuzzer's coverage
#               instrumentation, so that scripts/fuzz.sh runs its harnesses from this same build)
#               but the five long scripted runs, which drive the same code through the CLI for
#               minutes (scale, the behaviour digests, the report in Chromium, the fault-injection
#               run, whose fixture crashes on purpose, and the downloaded assets' 30 episodes);
#   asan-build  only builds build-asan/ ($BUILD_TARGETS: only those targets);
#   tsan        the worker pool in build-tsan/ (TSan, gcc): `generate` with worker threads and with
#               worker processes, and the reward service under concurrent load; any report fails.
# Usage: scripts/sanitizers.sh asan|asan-build|tsan
set -euo pipefail
cd "$(dirname "$0")/.."
here=$PWD

# One instrumented build for the suite and the fuzzers: a build of the core and the plugins is
# most of the test command's time on two cores. -O1 -g1: 40% less compile time than RelWithDebInfo,
# and Eigen still inlined. The learned reward model is left out of this build: libtorch is not
# instrumented, and its three translation units would double the build on two cores. So are the
# Python bindings: an instrumented module does not load into the uninstrumented interpreter.
asan_build() {
  BUILD_DIR=build-asan BUILD_TYPE=Debug bash scripts/build.sh -DDENSEREWARD_FUZZ=ON -DDENSEREWARD_SANITIZE=OFF \
    -DDENSEREWARD_TSAN=OFF -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DDENSEREWARD_WITH_LEARNED=OFF -DDENSEREWARD_WITH_ONNX=OFF -DDENSEREWARD_BUILD_BENCHMARKS=OFF -DDENSEREWARD_WITH_PYTHON=OFF \
    "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" "-DCMAKE_C_FLAGS_DEBUG=-O1 -g1"
}

case "${1:-}" in
  asan-build)
    asan_build
    ;;
  asan)
    # Simbody's six failure-mode episodes (minutes: its integrator runs at about real time) are
    # left to the ordinary run (scripts/test.sh runs four of them); its backend tests run here. The
    # long scripted runs (robosuite's robot generating, `label` rendering 2,900 frames: their code
    # runs here through mjcf_robot_test and robosuite_demos_test), and the third-party readers
    # (Python, not instrumented, over the commands the other tests cover), run in the ordinary build only.
    BUILD_TARGETS="" asan_build
    cd build-asan
    # No renderer threads: LeakSanitizer's check at exit stops every thread, and now and then it
    # crashed ("Tracer caught signal 11") on a thread of Mesa's that was exiting at that moment
    # (the shader cache's queue, ended by Mesa's own atexit handler). LP_NUM_THREADS=0 draws in the
    # calling thread and without the shader cache Mesa starts no thread at all. LeakSanitizer's
    # tracer has also crashed at the exit of a test that starts no thread (a physics backend test,
    # passed, under the load of two tests at once; 8 of 8 reruns clean): a test that fails is run
    # once more, so a finding of ASan or UBSan, which fails every run, still fails the suite.
    ASAN_OPTIONS="detect_leaks=1:strict_init_order=1" \
      LSAN_OPTIONS="suppressions=$here/tests/sanitizers/lsan.supp:print_suppressions=0" \
      UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" LP_NUM_THREADS=0 MESA_SHADER_CACHE_DISABLE=true \
      ctest --output-on-failure -j "$(nproc)" --repeat until-pass:2 \
        -E "scale_workers_shards_resume|behaviour_digests|report_in_chromium|isolation_fault_injection|registry_assets|robosuite_robot|label_robosuite_demos|third_party_readers|FailureModes.*/simbody"
    ;;
  tsan)
    BUILD_DIR=build-tsan BUILD_TYPE=Debug \
      BUILD_TARGETS="densereward fixture_fault densereward_mujoco densereward_mujoco_gl densereward_ompl densereward_antipodal densereward_success densereward_monotonic densereward_baselines fixture_flaky" \
      bash scripts/build.sh -DDENSEREWARD_TSAN=ON -DDENSEREWARD_SANITIZE=OFF "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" \
      "-DCMAKE_C_FLAGS_DEBUG=-O1 -g1"
    work=build-tsan/tsan-runs
    rm -rf "$work" && mkdir -p "$work"
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$here/tests/sanitizers/tsan.supp"
    cli=build-tsan/bin/densereward
    common=(--plugin-path build-tsan/tests/fixtures/faults generate tests/fixtures/configs/fault_mix.yaml
            --episodes 4 --no-previews --set cameras.0.width=32 --set cameras.0.height=32)
    echo "== generate, 2 worker threads =="
    "$cli" "${common[@]}" --workers 2 --isolation thread --set modes.1.fault=none --out "$work/threads"
    echo "== generate, 2 worker processes, a segfaulting plugin in the mix =="
    "$cli" "${common[@]}" --workers 2 --isolation process --set modes.1.fault=segv --set modes.1.every=3 --out "$work/processes"
    echo "== the reward service under load =="
    /usr/bin/python3 tests/integration/service/service_test.py "$cli" sdk/examples/reward_service_client build-tsan/tests/fixtures/scorers
    ;;
  *)
    echo "usage: scripts/sanitizers.sh asan|asan-build|tsan" >&2
    exit 2
    ;;
esac
