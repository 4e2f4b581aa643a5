#!/usr/bin/env bash
# Builds the fuzz harnesses (tests/fuzz/) with clang, libFuzzer, ASan and UBSan into build-fuzz/
# and runs each for FUZZ_SECONDS (default 30) over its committed corpus and regressions, from
# FUZZ_SEED (default 1: the same mutations every time, so a CI failure reproduces); new
# inputs go to build-fuzz/fuzz-runs/<harness>/corpus, crashes to .../crashes/. Prints one line
# per harness (executions, corpus size) and exits 1 when any harness crashed. The plugins are
# built with clang too (the loader refuses plugins of another toolchain).
# Usage: scripts/fuzz.sh [HARNESS ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-30}"
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(config urdf scene mesh hdf5_reader swift_export service_request)
plugins="densereward_mujoco densereward_mujoco_gl densereward_ompl densereward_antipodal densereward_success
  densereward_collision densereward_miss densereward_fall densereward_smooth densereward_recover densereward_monotonic
  densereward_mountain densereward_scaled densereward_dip_recover densereward_baselines densereward_oracle"
targets="$(printf 'fuzz_%s ' "${harnesses[@]}") $plugins"
BUILD_DIR=build-fuzz BUILD_TYPE=RelWithDebInfo BUILD_TARGETS="$(echo $targets)" bash scripts/build.sh \
  -DDENSEREWARD_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ > build-fuzz.log 2>&1 ||
  { tail -40 build-fuzz.log; exit 1; }
failed=0
printf '| harness | seconds | executions | exec/s | corpus | crashes |\n|---|---|---|---|---|---|\n'
for h in "${harnesses[@]}"; do
  work="build-fuzz/fuzz-runs/$h"
  rm -rf "$work" && mkdir -p "$work/corpus" "$work/crashes"
  seeds=("tests/fuzz/corpus/$h")
  [ -d "tests/fuzz/regressions/$h" ] && seeds+=("tests/fuzz/regressions/$h")
  # libhdf5 1.10.8 over-reads the heap with memcpy on some damaged object headers, inside its own
  # parser (inputs in tests/fuzz/hdf5_library/; `verify` reads each shard in a child process for
  # this). ASan's memcpy checks are off for the harnesses that read HDF5, so they keep finding
  # faults in this project's reading of the file; a segfault anywhere still counts.
  asan="detect_leaks=0:allocator_may_return_null=1"
  case "$h" in hdf5_reader|swift_export) asan="$asan:replace_intrin=0" ;; esac
  rc=0
  DENSEREWARD_PLUGIN_PATH="$PWD/build-fuzz/lib/densereward/plugins" LP_NUM_THREADS=1 \
    ASAN_OPTIONS="$asan" UBSAN_OPTIONS=print_stacktrace=1 \
    "build-fuzz/bin/fuzz_$h" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$work/crashes/" "$work/corpus" "${seeds[@]}" > "$work/log.txt" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log.txt" | grep -o '[0-9]*$' || echo 0)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$work/log.txt" | grep -o '[0-9]*$' || echo 0)
  crashes=$(find "$work/crashes" -type f | wc -l)
  corpus=$(find "$work/corpus" "${seeds[@]}" -type f | wc -l)
  printf '| %s | %s | %s | %s | %s | %s |\n' "$h" "$seconds" "${execs:-0}" "${rate:-0}" "$corpus" "$crashes"
  if [ "$rc" != 0 ] || [ "$crashes" != 0 ]; then
    failed=1
    echo "fuzz_$h failed (exit $rc); its log ends:"
    grep -A25 'ERROR:\|==ERROR\|deadly signal\|uncaught' "$work/log.txt" | head -60 || tail -30 "$work/log.txt"
    echo "crash inputs: $(find "$work/crashes" -type f | tr '\n' ' ')"
  fi
done
exit $failed
