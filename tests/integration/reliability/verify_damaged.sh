#!/usr/bin/env bash
# `verify` on shards damaged so that they crashed a fuzz harness or libhdf5 itself: exit 1 with
# the shard or episode named as corrupt, never a crash. Usage: verify_damaged.sh DENSEREWARD
# FUZZ_DIR WORK_DIR
set -euo pipefail
cli=$1 fuzz=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
n=0
for f in "$fuzz"/hdf5_library/* "$fuzz"/regressions/hdf5_reader/*; do
  d="$work/$(basename "$f")"
  mkdir -p "$d" && cp "$f" "$d/data_000.hdf5"
  rc=0
  "$cli" verify "$d" > "$d.txt" 2>&1 || rc=$?
  [ "$rc" = 1 ] || { cat "$d.txt"; echo "FAIL: verify on $(basename "$f") exited $rc, expected 1"; exit 1; }
  grep -q "^corrupt: data_000.hdf5" "$d.txt" || { cat "$d.txt"; echo "FAIL: $(basename "$f") not reported corrupt"; exit 1; }
  n=$((n + 1))
done
echo "verify reported all $n damaged shards as corrupt"
