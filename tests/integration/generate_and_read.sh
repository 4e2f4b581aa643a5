#!/usr/bin/env bash
# `densereward generate` end to end, the dataset read back by h5py, `inspect`, and bad outputs.
# Usage: generate_and_read.sh DENSEREWARD_BINARY CONFIG WORK_DIR
set -euo pipefail
cli=$1 config=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
"$cli" generate "$config" --episodes 3 --episodes-per-shard 2 --out "$work/ds" --seed 1 > "$work/log.txt" 2>&1 \
  || { cat "$work/log.txt"; exit 1; }
grep -q "wrote 3 episodes" "$work/log.txt"
ls "$work/ds/data_000.hdf5" "$work/ds/data_001.hdf5" > /dev/null  # two shards of at most 2
/usr/bin/python3 "$(dirname "$0")/read_dataset.py" "$work/ds" 3
"$cli" inspect "$work/ds" | grep -q "| data_001.hdf5 | 1 |"
# Not a dataset: exit 2 with a message.
set +e
"$cli" inspect "$work" > "$work/inspect.txt" 2>&1; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "is not a DenseReward dataset" "$work/inspect.txt"
# An output directory that cannot be made: exit 1, clear message.
set +e
"$cli" generate "$config" --episodes 1 --out /proc/densereward_cannot_write > "$work/bad.txt" 2>&1; rc=$?
set -e
[ "$rc" = 1 ] && grep -q "cannot create output directory '/proc/densereward_cannot_write'" "$work/bad.txt"
# A write error in the middle of a run (the second shard's file name is taken by a directory):
# exit 1 naming the file, and the first shard's episodes stay readable.
mkdir -p "$work/partial/data_001.hdf5"
set +e
"$cli" generate "$config" --episodes 3 --episodes-per-shard 2 --no-previews --out "$work/partial" > "$work/partial.txt" 2>&1; rc=$?
set -e
[ "$rc" = 1 ] || { cat "$work/partial.txt"; echo "expected exit 1, got $rc"; exit 1; }
grep -q "cannot create dataset file '.*data_001.hdf5'" "$work/partial.txt" || { cat "$work/partial.txt"; exit 1; }
/usr/bin/python3 -c "import h5py,sys; f=h5py.File(sys.argv[1]); n=len(f['data']); assert n == 2, n; print('first shard intact:', n, 'episodes')" "$work/partial/data_000.hdf5"
echo "generate_and_read: ok"
