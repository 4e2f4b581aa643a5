#!/usr/bin/env python3
"""Several `densereward mpc` runs on the same scenes, scene by scene: which scenes fail in every
run (the scene is hard) and which in one (noise, or that model).

Episode k of every task starts from scene k, so a scene's d_min is the mean over the tasks of
episode k. Each run is MPC_JSON[:ROW] (ROW: the scorer's row, `learned` by default). The runs must
have the same mpc.seed and episode count (the same scenes); a run that did not measure its row
(n/a) is refused. Prints a markdown table (scenes x runs), each run's mean with its standard error
over the scenes, the Pearson correlation of every pair of runs over the scenes, and how many scenes
each run and all of them leave above --fail metres. Standard library only.

Usage: mpc_scenes.py RUN [RUN ...] [--fail 0.15] [--label NAME ...]
  e.g. mpc_scenes.py a/mpc.json b/mpc.json:learned out/mpc.json:oracle_label"""
import argparse
import json
import math
import sys
from pathlib import Path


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
    scenes = [sum(v) / len(tasks) for v in zip(*[r[t]["d_min"] for t in tasks])]
    return (run.get("seed"), run.get("episodes")), scenes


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
    (seed, episodes), _ = loaded[0]
    for spec, ((s, e), _) in zip(a.runs, loaded):
        if (s, e) != (seed, episodes):
            sys.exit(f"{spec}: mpc.seed {s} with {e} episodes, but {a.runs[0]} has mpc.seed {seed} with "
                     f"{episodes}: not the same scenes")
    cols = [v for _, v in loaded]
    print(f"Scenes of mpc.seed {seed}: d_min (m) averaged over the tasks\n")
    print("| scene | " + " | ".join(labels) + " |")
    print("|---|" + "---|" * len(labels))
    for k, values in enumerate(zip(*cols)):
        print(f"| {k} | " + " | ".join(text(x) for x in values) + " |")
    print("| mean ± se | " + " | ".join("%s ± %s" % tuple(map(text, mean_se(v))) for v in cols) + " |")
    failed = [[x > a.fail for x in v] for v in cols]
    print(f"| scenes above {a.fail} m | " + " | ".join(str(sum(f)) for f in failed) + " |")
    print(f"\nScenes above {a.fail} m in every run: {sum(all(f) for f in zip(*failed))}")
    if len(cols) > 1:
        print("\nPearson correlation over the scenes:\n")
        for i in range(len(cols)):
            for j in range(i + 1, len(cols)):
                print(f"- {labels[i]} / {labels[j]}: {text(pearson(cols[i], cols[j]))}")


if __name__ == "__main__":
    main()
