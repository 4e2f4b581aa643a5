#!/usr/bin/env bash
# A dataset of all six modes read and trained on by robomimic 0.3.0 (its SequenceDataset and
# train.py with the default BC config), in the test virtual environment (scripts/python_env.sh).
# Usage: robomimic.sh DENSEREWARD_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
cli=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
python=$(bash "$src/scripts/python_env.sh")
# 84 x 84 frames (robomimic's usual size; its ResNet-18 trains on them on one CPU core).
"$cli" generate "$src/configs/all_modes.yaml" --episodes 8 --episodes-per-shard 100 --no-previews --seed 5 \
  --out "$work/ds" --set cameras.0.width=84 --set cameras.0.height=84 --set cameras.1.width=84 \
  --set cameras.1.height=84 > "$work/generate.txt" 2>&1 || { cat "$work/generate.txt"; exit 1; }
# The product's own split (split.json) is drawn by its evaluation; the shards' masks must agree.
"$cli" eval "$work/ds" --scorer oracle --split test --out "$work/eval" > "$work/eval.txt" 2>&1 \
  || { cat "$work/eval.txt"; exit 1; }
cd "$work"
"$python" "$src/tests/integration/robomimic_read_and_train.py" "$work/ds" "$work"
