#!/usr/bin/env bash
# `export lerobot` speed on one core: a 12-episode dataset of all six modes with two 224 x 224
# cameras (generated once into WORK_DIR), exported three times pinned to CPU 0; prints frames/s
# and where the time goes (cProfile of the last run). A benchmark, not a test.
# Usage: lerobot_export_bench.sh DENSEREWARD_BINARY WORK_DIR   (the test environment's Python:
# scripts/python_env.sh)
set -euo pipefail
cli=$1 work=$2
src=$(cd "$(dirname "$0")/../.." && pwd)
python=$(bash "$src/scripts/python_env.sh")
mkdir -p "$work"
if [ ! -f "$work/ds/stats.json" ]; then
  "$cli" generate "$src/configs/all_modes.yaml" --episodes 12 --no-previews --seed 11 --out "$work/ds" > "$work/generate.txt"
fi
for run in 1 2 3; do
  taskset -c 0 "$python" "$src/tools/lerobot_export.py" "$work/ds" --out "$work/lerobot" --overwrite
done
taskset -c 0 "$python" -m cProfile -s tottime "$src/tools/lerobot_export.py" "$work/ds" --out "$work/lerobot" --overwrite \
  | sed -n 1,14p
