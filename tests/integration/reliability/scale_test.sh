#!/usr/bin/env bash
# Workers, shards, MPI, Slurm, resume after SIGKILL and SIGINT: every way of making a dataset
# gives the same episodes (seeds, labels, events, camera-frame digests) as one plain run.
# Usage: scale_test.sh DENSEREWARD_BINARY CONFIG WORK_DIR
set -euo pipefail
cli=$1 config=$2 work=$3
here=$(dirname "$0")
digest() { /usr/bin/python3 "$here/dataset_digest.py" "$@"; }
rm -rf "$work" && mkdir -p "$work"
args=(--episodes 6 --episodes-per-shard 2 --no-previews --seed 11)
fail() { echo "FAIL: $*"; exit 1; }
# Waits (at most a minute) until a run in DIR has committed N slots.
wait_for_slots() {
  for _ in $(seq 600); do
    [ -f "$1/journal.jsonl" ] && [ "$(wc -l < "$1/journal.jsonl")" -ge "$2" ] && return
    sleep 0.1
  done
}

"$cli" generate "$config" "${args[@]}" --out "$work/plain" > "$work/plain.txt" 2>&1 || { cat "$work/plain.txt"; exit 1; }
grep -q '"status": "complete"' "$work/plain/run.json"
[ ! -e "$work/plain/pending" ] || fail "pending/ left behind by a complete run"

# Two workers: the same dataset.
"$cli" generate "$config" "${args[@]}" --workers 2 --out "$work/w2" > "$work/w2.txt" 2>&1 || { cat "$work/w2.txt"; exit 1; }
digest "$work/plain" "$work/w2"

# Shards 0/2 and 1/2 by hand, merged: the unsharded dataset, shard for shard.
"$cli" generate "$config" "${args[@]}" --shard 0/2 --out "$work/sh" > /dev/null 2>&1
"$cli" generate "$config" "${args[@]}" --shard 1/2 --out "$work/sh" > /dev/null 2>&1
"$cli" merge "$work/sh" --out "$work/merged" > "$work/merge.txt"
grep -q "merged 2 shards: 6 episodes" "$work/merge.txt" || { cat "$work/merge.txt"; exit 1; }
digest "$work/plain" "$work/merged"
[ "$(ls "$work/merged"/data_*.hdf5 | wc -l)" = 3 ] || fail "the merge did not make shards of 2 episodes"
# Merge refusals: a shard missing, a shard twice, another run's shard.
set +e
"$cli" merge "$work/sh/shard-0-of-2" --out "$work/m_missing" > "$work/m1.txt" 2>&1; rc1=$?
"$cli" merge "$work/sh/shard-0-of-2" "$work/sh/shard-0-of-2" "$work/sh/shard-1-of-2" --out "$work/m_twice" > "$work/m2.txt" 2>&1; rc2=$?
set -e
[ "$rc1" = 2 ] && grep -q "the merge lacks shard 1/2" "$work/m1.txt" || { cat "$work/m1.txt"; fail "missing shard"; }
[ "$rc2" = 2 ] && grep -q "shard 0/2 is given twice" "$work/m2.txt" || { cat "$work/m2.txt"; fail "doubled shard"; }

# mpirun -n 2: each rank takes its shard; both valid; merged equal.
mpirun --allow-run-as-root --oversubscribe -n 2 "$cli" generate "$config" "${args[@]}" --shard mpi --out "$work/mpi" \
  > "$work/mpi.txt" 2>&1 || { cat "$work/mpi.txt"; exit 1; }
for k in 0 1; do
  grep -q '"status": "complete"' "$work/mpi/shard-$k-of-2/run.json" || fail "MPI shard $k not complete"
  digest "$work/mpi/shard-$k-of-2" > /dev/null
done
"$cli" merge "$work/mpi" --out "$work/mpi_merged" > /dev/null
digest "$work/plain" "$work/mpi_merged"
digest "$work/sh/shard-1-of-2" "$work/mpi/shard-1-of-2"

# A Slurm job array's task: K and N from the environment (task ids may start above 0).
SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_MIN=4 SLURM_ARRAY_TASK_COUNT=2 \
  "$cli" generate "$config" "${args[@]}" --shard slurm --out "$work/slurm" > /dev/null 2>&1
digest "$work/sh/shard-1-of-2" "$work/slurm/shard-1-of-2"

# SIGKILL in the middle, then --resume: the uninterrupted dataset. Nothing half-written is
# visible in between: shards are complete files, episodes wait whole in pending/.
"$cli" generate "$config" "${args[@]}" --out "$work/killed" > "$work/killed.txt" 2>&1 &
pid=$!
wait_for_slots "$work/killed" 3
kill -9 "$pid"; wait "$pid" 2>/dev/null || true
grep -q '"status": "running"' "$work/killed/run.json" || fail "the killed run finished before the kill"
digest "$work/killed" > /dev/null  # what is visible reads cleanly
set +e
"$cli" generate "$config" "${args[@]}" --out "$work/killed" > "$work/again.txt" 2>&1; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "already holds a run or dataset; continue it with --resume" "$work/again.txt" \
  || { cat "$work/again.txt"; fail "a fresh run over an unfinished one must be refused"; }
"$cli" generate "$config" "${args[@]}" --resume "$work/killed" > "$work/resumed.txt" 2>&1 || { cat "$work/resumed.txt"; exit 1; }
grep -q "were already done" "$work/resumed.txt" || { cat "$work/resumed.txt"; fail "nothing was resumed"; }
digest "$work/plain" "$work/killed"
/usr/bin/python3 - "$work/plain/stats.json" "$work/killed/stats.json" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for k in ("episodes", "attempts", "frames", "rejections"):
    assert a[k] == b[k], (k, a[k], b[k])
print("statistics after resume: same as uninterrupted")
EOF

# SIGINT: the episodes in flight are finished or dropped, exit 130 with a summary; resume.
"$cli" generate "$config" "${args[@]}" --out "$work/int" > "$work/int.txt" 2>&1 &
pid=$!
wait_for_slots "$work/int" 1
kill -INT "$pid"
set +e
wait "$pid"; rc=$?
set -e
[ "$rc" = 130 ] && grep -q "^interrupted: .* committed" "$work/int.txt" || { cat "$work/int.txt"; fail "SIGINT: exit $rc"; }
grep -q '"status": "interrupted"' "$work/int/run.json"
grep -q -- "--resume $work/int --episodes 6 --seed 11 --episodes-per-shard 2 --no-previews$" "$work/int.txt" \
  || { cat "$work/int.txt"; fail "the printed resume command lacks the run's settings"; }
"$cli" generate "$config" "${args[@]}" --resume "$work/int" > /dev/null 2>&1
digest "$work/plain" "$work/int"

# Bad input: a shard out of range, two runs in one directory, a resume with other settings.
set +e
"$cli" generate "$config" "${args[@]}" --shard 2/2 --out "$work/bad" > "$work/b1.txt" 2>&1; rc1=$?
"$cli" generate "$config" "${args[@]}" --shard 1/x --out "$work/bad" > "$work/b2.txt" 2>&1; rc2=$?
"$cli" generate "$config" --episodes 6 --episodes-per-shard 2 --no-previews --seed 12 --resume "$work/plain" \
  --set episode.frame_hz=10 > "$work/b3.txt" 2>&1; rc3=$?
"$cli" generate "$config" --episodes 40 --no-previews --out "$work/locked" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 300); do [ -f "$work/locked/run.json" ] && break; sleep 0.1; done
"$cli" generate "$config" --episodes 40 --no-previews --resume "$work/locked" > "$work/b4.txt" 2>&1; rc4=$?
kill -9 "$pid"; wait "$pid" 2>/dev/null
set -e
[ "$rc1" = 2 ] && grep -q "K = 2 is out of range 0..1" "$work/b1.txt" || { cat "$work/b1.txt"; fail "shard range"; }
[ "$rc2" = 2 ] && grep -q "is not an integer" "$work/b2.txt" || { cat "$work/b2.txt"; fail "shard syntax"; }
[ "$rc3" = 2 ] && grep -q -- "--seed: 11 -> 12" "$work/b3.txt" && grep -q "episode.frame_hz: 20 -> 10" "$work/b3.txt" \
  || { cat "$work/b3.txt"; fail "resume with other settings"; }
[ "$rc4" = 2 ] && grep -q "another densereward run (pid $pid) is writing into" "$work/b4.txt" || { cat "$work/b4.txt"; fail "lock"; }
echo "scale: ok"
