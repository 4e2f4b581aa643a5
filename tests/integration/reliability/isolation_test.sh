#!/usr/bin/env bash
# Crash isolation and fault injection: a plugin fixture that segfaults, aborts, hangs, eats memory
# or sends NaN commands, a worker process killed from outside, and a full disk. Each fault costs
# the attempt in flight and nothing else: every other episode is written whole (verify passes,
# the success episodes are those of a run without the fault), a plugin failing every attempt is
# stopped by name, and a run stopped by the disk resumes to the uninterrupted dataset.
# Prints one row per fault for the fault table. Usage: isolation_test.sh DENSEREWARD CONFIG
# FAULT_PLUGIN_DIR WORK_DIR
set -euo pipefail
cli=$1 config=$2 plugins=$3 work=$4
here=$(dirname "$0")
digest() { /usr/bin/python3 "$here/dataset_digest.py" "$@"; }
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
settings=(--episodes 6 --no-previews --seed 5 --episodes-per-shard 3)
args=(--plugin-path "$plugins" generate "$config" "${settings[@]}")
table=()
# run NAME EXPECTED_RC ARGS...: a run into $work/NAME, its output in $work/NAME.txt.
run() {
  local name=$1 want=$2; shift 2
  local rc=0
  "$cli" "${args[@]}" --out "$work/$name" "$@" > "$work/$name.txt" 2>&1 || rc=$?
  [ "$rc" = "$want" ] || { cat "$work/$name.txt"; fail "$name: exit $rc, expected $want"; }
}
stat() { /usr/bin/python3 -c "import json,sys; print(eval(sys.argv[2], {}, json.load(open(sys.argv[1]))))" "$work/$1/stats.json" "$2"; }
# The success episodes of run NAME are exactly those of the run without a fault.
success_intact() {
  diff <(digest "$work/clean" | grep 'mode=success') <(digest "$work/$1" | grep 'mode=success') > /dev/null ||
    fail "$1: the success episodes differ from the run without the fault"
  "$cli" verify "$work/$1" > "$work/$1.verify.txt" || { cat "$work/$1.verify.txt"; fail "$1: verify"; }
}
row() {  # fault, attempts lost to it, committed episodes lost, run
  table+=("| $1 | $2 | $3 | $(stat "$4" 'episodes') |")
}

run clean 0 --workers 2 --set modes.1.fault=none
[ "$(stat clean 'isolation')" = process ] || fail "two workers should default to process isolation"

# A segfault on a third of the seeds: the run completes; each crash costs its attempt.
run segv 0 --workers 2 --set modes.1.fault=segv --set modes.1.every=3
grep -q "worker crashed (SIGSEGV) in plugin 'fault' (failure_mode)" "$work/segv/stats.md" || fail "segv: no crash in the statistics"
[ "$(stat segv 'episodes')" = 6 ] || fail "segv: not 6 episodes"
[ "$(stat segv 'worker_restarts')" -ge 1 ] || fail "segv: no worker restart counted"
success_intact segv
row "segfault (SIGSEGV)" "$(stat segv 'sum(v for k, v in rejections.items() if "SIGSEGV" in k)')" 0 segv

# An abort on every seed: the plugin is stopped by name after 3 attempts; the success episodes stay.
run abort 1 --workers 2 --set modes.1.fault=abort --set modes.1.every=1
grep -q "plugin 'fault' (failure_mode, .*fault.so) failed on 3 seeds in a row" "$work/abort.txt" || { cat "$work/abort.txt"; fail "abort: the plugin was not stopped by name"; }
grep -q "worker crashed (SIGABRT)" "$work/abort/stats.md" || fail "abort: no SIGABRT in the statistics"
[ "$(stat abort 'modes["success"]["episodes"]')" = 3 ] || fail "abort: the success episodes are not all there"
success_intact abort
row "abort (SIGABRT) on every seed" "$(stat abort 'modes["fault"]["attempts"]')" 0 abort

# A hang: killed after --attempt-timeout; a plugin eating memory: killed at --worker-memory.
run hang 0 --workers 2 --attempt-timeout 5 --set modes.1.fault=hang --set modes.1.every=3
grep -q "worker timed out (attempt longer than 5 s) in plugin 'fault'" "$work/hang/stats.md" || fail "hang: no timeout in the statistics"
success_intact hang
row "hang (timeout 5 s)" "$(stat hang 'sum(v for k, v in rejections.items() if "timed out" in k)')" 0 hang
run oom 0 --workers 2 --worker-memory 800 --set modes.1.fault=oom --set modes.1.every=3
grep -q "worker over its memory limit (800 MB) in plugin 'fault'" "$work/oom/stats.md" || fail "oom: no memory fault in the statistics"
success_intact oom
row "memory blow-up (limit 800 MB)" "$(stat oom 'sum(v for k, v in rejections.items() if "memory" in k)')" 0 oom

# NaN commands (threads): rejected as a physics fault, never written.
run nan 0 --workers 1 --set modes.1.fault=nan --set modes.1.every=3
grep -q "physics fault: a joint command is not finite" "$work/nan/stats.md" || fail "nan: not rejected as a physics fault"
success_intact nan
row "NaN joint commands" "$(stat nan 'sum(v for k, v in rejections.items() if "not finite" in k)')" 0 nan

# A worker process killed from outside (the kernel's OOM killer, an operator): one attempt lost.
"$cli" "${args[@]}" --out "$work/sigkill" --workers 2 --set modes.1.fault=none > "$work/sigkill.txt" 2>&1 &
supervisor=$!
for _ in $(seq 600); do
  worker=$(pgrep -P "$supervisor" | head -n 1 || true)
  [ -n "$worker" ] && [ -f "$work/sigkill/journal.jsonl" ] && break
  sleep 0.1
done
sleep 0.5
kill -KILL "$worker"
wait "$supervisor" || { cat "$work/sigkill.txt"; fail "sigkill: the run did not complete"; }
grep -q "worker crashed (SIGKILL)" "$work/sigkill/stats.md" || fail "sigkill: the killed attempt is not in the statistics"
[ "$(stat sigkill 'episodes')" = 6 ] || fail "sigkill: not 6 episodes"
"$cli" verify "$work/sigkill" > /dev/null || fail "sigkill: verify"
# The killed attempt's seed was tried again: the dataset is the one of the run without the kill.
digest "$work/clean" "$work/sigkill" > /dev/null || fail "sigkill: the dataset differs from the run without the kill"
row "worker SIGKILL from outside" "$(stat sigkill 'sum(v for k, v in rejections.items() if "SIGKILL" in k)')" 0 sigkill

# A full disk (every file limited to 2.5 MB: an episode fits, a shard of three does not; writes fail with EFBIG): the run stops with an error
# naming the file; a resume once there is room gives the run that never failed.
rc=0
(trap '' XFSZ; ulimit -f 2500; exec "$cli" "${args[@]}" --out "$work/disk" --workers 2 --set modes.1.fault=none) > "$work/disk.txt" 2>&1 || rc=$?
[ "$rc" != 0 ] || fail "disk: a run that cannot write succeeded"
grep -q "error: .*$work/disk" "$work/disk.txt" || { cat "$work/disk.txt"; fail "disk: the error does not name the file"; }
committed=$( [ -f "$work/disk/journal.jsonl" ] && wc -l < "$work/disk/journal.jsonl" || echo 0)
"$cli" --plugin-path "$plugins" generate "$config" "${settings[@]}" --resume "$work/disk" --set modes.1.fault=none > "$work/disk-resume.txt" 2>&1 ||
  { cat "$work/disk-resume.txt"; fail "disk: resume"; }
digest "$work/clean" "$work/disk" > /dev/null || fail "disk: the resumed dataset differs from the run without the fault"
table+=("| disk full (EFBIG writing the first shard) | 0 (run stopped, $committed slots committed) | 0 | 6 after --resume |")

echo "| fault injected | attempts lost to it | committed episodes lost | episodes in the dataset |"
echo "|---|---|---|---|"
printf '%s\n' "${table[@]}"
