#!/usr/bin/env bash
# Runs each fuzz harness (tests/fuzz/) for FUZZ_SECONDS (default 30) over its committed corpus and
# regressions, from FUZZ_SEED (default 1: the same mutations every time, so a CI failure
# reproduces). The harnesses and the plugins they load come from build-asan/, the instrumented
# build the sanitizer suite runs in (clang, libFuzzer, ASan, UBSan: scripts/sanitizers.sh; the
# loader refuses plugins of another toolchain); what is not built there yet is built first. New
# inputs go to build-asan/fuzz-runs/<harness>/corpus, crashes to .../crashes/. Prints one line
# per harness (executions, corpus size) and exits 1 when any harness crashed.
# Usage: scripts/fuzz.sh [HARNESS ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-30}"
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(config urdf scene mesh hdf5_reader swift_export service_request service_http demo_mjcf)
plugins="densereward_mujoco densereward_mujoco_gl densereward_ompl densereward_antipodal densereward_success
  densereward_collision densereward_miss densereward_fall densereward_smooth densereward_recover densereward_monotonic
  densereward_mountain densereward_scaled densereward_dip_recover densereward_baselines densereward_oracle"
targets="$(printf 'fuzz_%s ' "${harnesses[@]}") $plugins"
BUILD_TARGETS="$(echo $targets)" bash scripts/sanitizers.sh asan-build > build-fuzz.log 2>&1 ||
  { tail -40 build-fuzz.log; exit 1; }
failed=0
printf '| harness | seconds | executions | exec/s | corpus | crashes | libhdf5 crashes |\n|---|---|---|---|---|---|---|\n'
for h in "${harnesses[@]}"; do
  work="build-asan/fuzz-runs/$h"
  rm -rf "$work" && mkdir -p "$work/corpus" "$work/crashes"
  seeds=("tests/fuzz/corpus/$h")
  [ -d "tests/fuzz/regressions/$h" ] && seeds+=("tests/fuzz/regressions/$h")
  # libhdf5 1.10.8 over-reads the heap with memcpy on some damaged object headers, inside its own
  # parser (inputs in tests/fuzz/hdf5_library/; `verify` reads each shard in a child process for
  # this). ASan's memcpy checks are off for the harnesses that read HDF5, so they keep finding
  # faults in this project's reading of the file; a segfault anywhere still counts.
  # libhdf5 also sizes its metadata buffers from the file (a damaged local heap asks malloc for
  # 4 GB, which Linux grants without touching it, and the read then fails): for these harnesses
  # single mallocs up to 8 GB are not findings.
  # And it keeps some memory for every damaged file it failed to read (about 250 KB in the
  # fuzzer's runs), so these harnesses may grow to 4 GB resident in a run.
  asan="detect_leaks=0:allocator_may_return_null=1"
  malloc_limit=2048 rss_limit=2048
  case "$h" in hdf5_reader|swift_export) asan="$asan:replace_intrin=0"; malloc_limit=8192 rss_limit=4096 ;; esac
  # A crash (or a malloc over the limit) whose first frame outside libc, malloc and the sanitizers
  # is in libhdf5 is a known bug of libhdf5 1.10.8 (see tests/fuzz/README.md): its input is kept in
  # .../hdf5_library/, counted, and fuzzing goes on from the next seed with the corpus found so
  # far; any other crash is a finding.
  rc=0 seed="${FUZZ_SEED:-1}" start=$SECONDS execs_sum=0 library_crashes=0
  mkdir -p "$work/hdf5_library"
  while :; do
    left=$((seconds - (SECONDS - start)))
    [ "$left" -gt 0 ] || break
    rc=0
    DENSEREWARD_PLUGIN_PATH="$PWD/build-asan/lib/densereward/plugins" LP_NUM_THREADS=1 \
      ASAN_OPTIONS="$asan" UBSAN_OPTIONS=print_stacktrace=1 \
      "build-asan/bin/fuzz_$h" -seed="$seed" -max_total_time="$left" -timeout=20 -rss_limit_mb="$rss_limit" \
      -malloc_limit_mb="$malloc_limit" -max_len=65536 -print_final_stats=1 -artifact_prefix="$work/crashes/" \
      "$work/corpus" "${seeds[@]}" > "$work/log.txt" 2>&1 || rc=$?
    n=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log.txt" | grep -o '[0-9]*$' || true)
    if [ -z "$n" ]; then n=$(grep -o '^#[0-9]*' "$work/log.txt" | tail -n 1 | tr -d '#' || true); fi
    execs_sum=$((execs_sum + ${n:-0}))
    [ "$rc" != 0 ] || break
    first=$(grep -E '^ +#[0-9]+ ' "$work/log.txt" | grep -vE 'libc\.so|libasan|__asan|libclang_rt|sanitizer|__interceptor|memcpy|memmove| in malloc | in calloc | in realloc |fuzzer::|libstdc\+\+' | head -n 1)
    case "$first" in
      *libhdf5*)
        library_crashes=$((library_crashes + 1))
        mv "$work"/crashes/* "$work/hdf5_library/" 2>/dev/null || true
        cp "$work/log.txt" "$work/hdf5_library/log-$library_crashes.txt"
        seed=$((seed + 1)) rc=0 ;;
      *) break ;;
    esac
  done
  execs=$execs_sum
  rate=$((execs_sum / (seconds > 0 ? seconds : 1)))
  crashes=$(find "$work/crashes" -type f | wc -l)
  corpus=$(find "$work/corpus" "${seeds[@]}" -type f | wc -l)
  printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$h" "$seconds" "${execs:-0}" "${rate:-0}" "$corpus" "$crashes" "$library_crashes"
  if [ "$rc" != 0 ] || [ "$crashes" != 0 ]; then
    failed=1
    echo "fuzz_$h failed (exit $rc); its log ends:"
    grep -A25 'ERROR:\|==ERROR\|deadly signal\|uncaught' "$work/log.txt" | head -60 || tail -30 "$work/log.txt"
    echo "crash inputs: $(find "$work/crashes" -type f | tr '\n' ' ')"
  fi
done
exit $failed
