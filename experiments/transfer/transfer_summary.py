#!/usr/bin/env python3
"""The table of experiments/transfer/transfer_experiment.sh: MAE and VOC of each model on each test set, mean +- sd
over the trainer seeds. Usage: transfer_summary.py OUT SEED..."""
import json
import statistics
import sys

out, seeds = sys.argv[1], sys.argv[2:]
tests = ["plain", "randomized", "heldout"]


def metric(train, test, key):
    values = []
    for s in seeds:
        with open(f"{out}/eval/{train}_s{s}_on_{test}/eval.json") as f:
            v = json.load(f)[key]
        if isinstance(v, dict):  # MAE: per source and mode; every frame of the set
            v = v["all"]["all"]
        if v is not None:
            values.append(v)
    return values


def text(values):
    if not values:
        return "n/a"
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{statistics.mean(values):.3f} +- {statistics.stdev(values):.3f}"


print(f"# Transfer to unseen appearances ({len(seeds)} trainer seed(s): {', '.join(seeds)})\n")
print("| trained on | MAE plain | MAE randomised | MAE held-out | VOC plain | VOC randomised | VOC held-out |")
print("|---|---|---|---|---|---|---|")
for train in ["plain", "randomized"]:
    maes = [text(metric(train, t, "mae")) for t in tests]
    vocs = [text(metric(train, t, "voc")) for t in tests]
    print(f"| {train} scenes | " + " | ".join(maes + vocs) + " |")
cost = [r - p for r, p in zip(metric("randomized", "plain", "mae"), metric("plain", "plain", "mae"))]
gain = [p - r for r, p in zip(metric("randomized", "heldout", "mae"), metric("plain", "heldout", "mae"))]
print(f"\nThe randomised model's cost in distribution (its MAE on plain scenes minus the plain model's, per seed): "
      f"{text(cost)}.")
print(f"Its gain on the held-out appearances (the plain model's MAE minus its own, per seed): {text(gain)}.")
