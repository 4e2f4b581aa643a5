#!/usr/bin/env bash
# A dataset of all six modes in the third-party tools that read such data, in the test virtual
# environment (scripts/python_env.sh): robomimic 0.3.0 (its SequenceDataset, and train.py with the
# default BC config), ms-swift 4.6.0 (load_dataset, strict) on the `export swift` JSONL, and
# LeRobot 0.4.4 (LeRobotDataset, its RA-BC progress reader) on the `export lerobot` output.
# Usage: third_party_readers.sh DENSEREWARD_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
cli=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
python=$(bash "$src/scripts/python_env.sh")
# Everything is local: LeRobot and ms-swift must not reach the Hugging Face hub.
export HF_HUB_OFFLINE=1 HF_DATASETS_OFFLINE=1
# 84 x 84 frames (robomimic's usual size; its ResNet-18 trains on them on one CPU core).
"$cli" generate "$src/configs/all_modes.yaml" --episodes 8 --episodes-per-shard 100 --no-previews --seed 5 \
  --out "$work/ds" --set cameras.0.width=84 --set cameras.0.height=84 --set cameras.1.width=84 \
  --set cameras.1.height=84 > "$work/generate.txt" 2>&1 || { cat "$work/generate.txt"; exit 1; }
# The product's own split (split.json) is drawn by its evaluation; the shards' masks must agree.
"$cli" eval "$work/ds" --scorer oracle --split test --out "$work/eval" > "$work/eval.txt" 2>&1 \
  || { cat "$work/eval.txt"; exit 1; }
cd "$work"
"$python" "$src/tests/integration/readers/robomimic_read_and_train.py" "$work/ds" "$work"
for side in train test; do
  "$cli" export swift "$work/ds" --split "$side" --every 5 --out "$work/swift/$side.jsonl" > /dev/null
done
"$python" "$src/tests/integration/readers/swift_load.py" "$work/swift/train.jsonl" "$work/swift/test.jsonl"
DENSEREWARD_PYTHON=$python "$cli" export lerobot "$work/ds" --out "$work/lerobot" > "$work/lerobot.txt" 2>&1 \
  || { cat "$work/lerobot.txt"; exit 1; }
grep -q "wrote 8 episodes, .* frames, 2 cameras to .* as LeRobot v3.0" "$work/lerobot.txt" || { cat "$work/lerobot.txt"; exit 1; }
"$python" "$src/tests/integration/readers/lerobot_load.py" "$work/ds" "$work/lerobot"
# An --out that holds something is refused unless --overwrite; what is there stays.
set +e
DENSEREWARD_PYTHON=$python "$cli" export lerobot "$work/ds" --out "$work/lerobot" > "$work/again.txt" 2>&1; rc=$?
set -e
[ "$rc" = 1 ] && grep -q "is not empty; choose another --out or pass --overwrite" "$work/again.txt" \
  && [ -f "$work/lerobot/meta/info.json" ] || { cat "$work/again.txt"; echo "expected a refusal, got $rc"; exit 1; }
echo "third_party_readers: ok"
