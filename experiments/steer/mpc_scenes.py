#!/usr/bin/env python3
"""Several `densereward mpc` runs on the same scenes, scene by scene: which scenes fail in every
run (the scene is hard) and which in one (noise, or that model).

Episode k of every task starts from scene k, so a scene's d_min is the mean over the tasks of
episode k. Each run is MPC_JSON[:ROW] (ROW: the scorer's row, `learned` by default). The runs must
have the same mpc.seed and episode count (the same scenes); a run that did not measure its row
(n/a) is refused. Prints a markdown table (scenes x runs), each run's mean with its standard error
over the scenes, the Pearson correlation of every pair of runs over the scenes, how many scenes
each run and all of them leave above --fail metres, the intra-class correlation of a scene's
tasks in each run, and every run's paired difference from the
first over the same scenes: its mean, se over the scenes and 95% bootstrap interval (2,000
resamples of the scenes). Standard library and experiments/common only.

Usage: mpc_scenes.py RUN [RUN ...] [--fail 0.15] [--label NAME ...]
  e.g. mpc_scenes.py a/mpc.json b/mpc.json:learned out/mpc.json:oracle_label"""
import argparse
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "common"))
from stats import bootstrap_interval  # noqa: E402


def intraclass_correlation(groups):
    """ICC(1) of a one-way random-effects model: the share of the variance of the values that lies
    between the groups (here a scene's tasks), (MSB - MSW) / (MSB + (k - 1) MSW) for groups of k
    values; NaN when it is undefined (fewer than two groups or values per group, or no variance)."""
    n, k = len(groups), len(groups[0]) if groups else 0
    if n < 2 or k < 2 or any(len(g) != k for g in groups):
        return float("nan")
    grand = sum(map(sum, groups)) / (n * k)
    msb = k * sum((sum(g) / k - grand) ** 2 for g in groups) / (n - 1)
    msw = sum((x - sum(g) / k) ** 2 for g in groups for x in g) / (n * (k - 1))
    if msb + (k - 1) * msw == 0:
        return float("nan")
    return (msb - msw) / (msb + (k - 1) * msw)


def scenes_of(spec):
    path, _, row = spec.partition(":")
    row = row or "learned"
    try:
        run = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        sys.exit(f"{path}: {e}")
    rows = run.get("rows", {})
    if row not in rows:
        sys.exit(f"{path}: no row '{row}' (rows: {', '.join(sorted(rows)) or 'none'})")
    r = rows[row]
    tasks = [t for t, v in r.items() if isinstance(v, dict) and "d_min" in v]
    if not tasks or any(not r[t]["d_min"] for t in tasks):
        sys.exit(f"{path}: row '{row}' measured nothing (n/a)")
    per_scene = [list(v) for v in zip(*[r[t]["d_min"] for t in tasks])]  # a scene's tasks
    scenes = [sum(v) / len(tasks) for v in per_scene]
    return (run.get("seed"), run.get("episodes")), scenes, intraclass_correlation(per_scene)


def mean_se(v):
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, float("nan")
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v))


def pearson(a, b):
    ma, mb = sum(a) / len(a), sum(b) / len(b)
    sa = math.sqrt(sum((x - ma) ** 2 for x in a))
    sb = math.sqrt(sum((y - mb) ** 2 for y in b))
    if sa == 0 or sb == 0:
        return float("nan")  # a run that is the same on every scene correlates with nothing
    return sum((x - ma) * (y - mb) for x, y in zip(a, b)) / (sa * sb)


def text(v):
    return "n/a" if math.isnan(v) else f"{v:.3f}"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", metavar="RUN", help="MPC_JSON[:ROW]")
    p.add_argument("--fail", type=float, default=0.15, help="a scene above this d_min (m) failed")
    p.add_argument("--label", nargs="*", default=[], help="a name per run (default: its path)")
    a = p.parse_args()
    if a.label and len(a.label) != len(a.runs):
        sys.exit(f"--label: {len(a.label)} names for {len(a.runs)} runs")
    labels = a.label or a.runs
    loaded = [scenes_of(r) for r in a.runs]
    (seed, episodes), _, _ = loaded[0]
    for spec, ((s, e), _, _) in zip(a.runs, loaded):
        if (s, e) != (seed, episodes):
            sys.exit(f"{spec}: mpc.seed {s} with {e} episodes, but {a.runs[0]} has mpc.seed {seed} with "
                     f"{episodes}: not the same scenes")
    cols = [v for _, v, _ in loaded]
    print(f"Scenes of mpc.seed {seed}: d_min (m) averaged over the tasks\n")
    print("| scene | " + " | ".join(labels) + " |")
    print("|---|" + "---|" * len(labels))
    for k, values in enumerate(zip(*cols)):
        print(f"| {k} | " + " | ".join(text(x) for x in values) + " |")
    print("| mean ± se | " + " | ".join("%s ± %s" % tuple(map(text, mean_se(v))) for v in cols) + " |")
    failed = [[x > a.fail for x in v] for v in cols]
    print(f"| scenes above {a.fail} m | " + " | ".join(str(sum(f)) for f in failed) + " |")
    print("| ICC of a scene's tasks | " + " | ".join(text(icc) for _, _, icc in loaded) + " |")
    print(f"\nScenes above {a.fail} m in every run: {sum(all(f) for f in zip(*failed))}")
    print("\nICC: the share of the episodes' variance that lies between scenes (one-way random effects, "
          "ICC(1), a scene's tasks as its group): with ICC r, a set of n scenes x k tasks is worth "
          "n k / (1 + (k - 1) r) independent episodes.")
    if len(cols) > 1:
        print("\nPearson correlation over the scenes:\n")
        for i in range(len(cols)):
            for j in range(i + 1, len(cols)):
                print(f"- {labels[i]} / {labels[j]}: {text(pearson(cols[i], cols[j]))}")
        print(f"\nPaired differences over the {len(cols[0])} scenes (run - {labels[0]}; mean ± se over the "
              "scenes, 95% bootstrap interval resampling the scenes; an interval excluding 0 is a difference "
              "these scenes show):\n")
        for j in range(1, len(cols)):
            diff = [b - a for a, b in zip(cols[0], cols[j])]
            lo, hi = bootstrap_interval(diff, lambda d: sum(d) / len(d))
            m, se = mean_se(diff)
            interval = "n/a" if lo is None else f"[{lo:.3f}, {hi:.3f}]"
            print(f"- {labels[j]} - {labels[0]}: {text(m)} ± {text(se)} (se), 95% {interval}")


if __name__ == "__main__":
    main()
