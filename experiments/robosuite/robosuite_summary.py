#!/usr/bin/env python3
"""The tables of experiments/robosuite/robosuite_experiment.sh: each model's MAE on each test set over every
frame, with a 95% bootstrap interval over episodes (2,000 resamples of the episodes, seeded), per mode of
the branched PickPlaceCan set, and VOC over the success episodes; mean +- sd over the trainer seeds.
Usage: robosuite_summary.py OUT SEED..."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "common"))
from stats import frame_mae, mean_sd  # noqa: E402

out, seeds = sys.argv[1], sys.argv[2:]
tests = [("plain_test", "product scenes (in-source)"), ("robosuite_lift", "robosuite Lift demos"),
         ("robosuite_pickplacecan", "robosuite PickPlaceCan demos + branches")]
trains = [("plain", "plain scenes"), ("randomized", "randomised scenes")]


def evaluation(name):
    with open(f"{out}/eval/{name}/eval.json") as f:
        return json.load(f)


def runs(train, test):
    """The evaluations of one row on one test set: a model per trainer seed, or the constant baseline."""
    if train == "constant":
        return [evaluation(f"constant_on_{test}")]
    return [evaluation(f"{train}_s{s}_on_{test}") for s in seeds]


def cell(train, test, select=lambda e: True):
    rows = [frame_mae([e for e in r["episodes"] if select(e)]) for r in runs(train, test)]
    if any(r[0] is None for r in rows):
        return "n/a"
    text = mean_sd([r[0] for r in rows], "+-")
    if any(r[1] is None for r in rows):  # one episode: no interval
        return text
    lo, hi = min(r[1] for r in rows), max(r[2] for r in rows)
    return f"{text} [{lo:.3f}, {hi:.3f}]"


def count(test, select=lambda e: True):
    eps = [e for e in runs(trains[0][0], test)[0]["episodes"] if select(e)]
    return len(eps), sum(len(e["predicted"]) for e in eps)


rows = trains + [("constant", "a constant 0.2 (no model)")]
print(f"# A model trained on the product's scenes, on robosuite's demonstrations ({len(seeds)} trainer seed(s): "
      f"{', '.join(seeds)})\n")
print("MAE over every frame (lower is better): mean +- sd over the trainer seeds, and in brackets the widest "
      "95% bootstrap interval over episodes among the seeds. VOC over the success episodes: mean +- sd.\n")
print("| trained on | " + " | ".join(f"MAE {name}" for _, name in tests) + " | " +
      " | ".join(f"VOC {name}" for _, name in tests) + " |")
print("|---|" + "---|" * (2 * len(tests)))
for train, name in rows:
    maes = [cell(train, t) for t, _ in tests]
    vocs = [mean_sd([r["voc"] for r in runs(train, t)], "+-") for t, _ in tests]
    print(f"| {name} | " + " | ".join(maes + vocs) + " |")
print("\n| test set | episodes | frames |\n|---|---|---|")
for t, name in tests:
    n, frames = count(t)
    print(f"| {name} | {n} | {frames} |")

test = "robosuite_pickplacecan"
modes = sorted({e["failure_mode"] for e in runs(trains[0][0], test)[0]["episodes"]})
print("\n## PickPlaceCan by mode: the demos (success) and their branches\n")
print("| trained on | " + " | ".join(f"{m} ({count(test, lambda e, m=m: e['failure_mode'] == m)[0]})" for m in modes) + " |")
print("|---|" + "---|" * len(modes))
for train, name in rows:
    print(f"| {name} | " + " | ".join(cell(train, test, lambda e, m=m: e["failure_mode"] == m) for m in modes) + " |")
