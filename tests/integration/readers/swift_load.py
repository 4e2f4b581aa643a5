"""The `export swift` JSONL of both sides of the split, loaded by ms-swift 4.6.0 as a fine-tuning
run loads a custom dataset (swift.dataset.load_dataset with strict=True): every sample is taken,
each has as many <image> tags as images, and no episode has samples on both sides.

Usage: swift_load.py TRAIN_JSONL TEST_JSONL
"""
import os
import sys

from swift.dataset import load_dataset


def episodes(path):
    dataset, _ = load_dataset([path], strict=True)
    lines = sum(1 for _ in open(path))
    if len(dataset) != lines:
        sys.exit(f"FAIL: ms-swift loaded {len(dataset)} of the {lines} samples of {path}")
    seen = set()
    for row in dataset:
        user = next(m["content"] for m in row["messages"] if m["role"] == "user")
        if user.count("<image>") != len(row["images"]):
            sys.exit(f"FAIL: {user.count('<image>')} <image> tags for {len(row['images'])} images")
        for image in row["images"]:
            path_ = image["path"] if isinstance(image, dict) else image
            seen.add(os.path.basename(os.path.dirname(path_)))
    return len(dataset), seen


train_n, train = episodes(sys.argv[1])
test_n, test = episodes(sys.argv[2])
if not train_n or not test_n:
    sys.exit(f"FAIL: {train_n} train and {test_n} test samples")
if train & test:
    sys.exit(f"FAIL: episodes {sorted(train & test)} have samples on both sides")
print(f"ms-swift: {train_n} train samples of {len(train)} episodes and {test_n} test samples of {len(test)} "
      "episodes loaded with strict=True, no episode on both sides")
