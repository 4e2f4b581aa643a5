#!/usr/bin/env python3
"""A picture of experiments/steer/steer_experiment.sh's DAgger rounds: MPC's mean d_min per round of one
trainer seed, on the evaluation's scenes (OUT/mpc/NAME) and on every other set of scenes the model
steered through (the next round's recording, OUT/groups/mpc_NAME, and each --more DIR/NAME), with
random, oracle_label and the 0.10 m target as lines. The evaluation's mean carries its standard
error over the scenes (episode k of every task starts from scene k). One panel per trainer seed.
Needs matplotlib (the test environment's virtual environment has it: scripts/python_env.sh).

Usage: steer_rounds_plot.py OUT PNG [--seed S ...] [--arch v2] [--more DIR ...]"""
import argparse
import json
import re
import sys
from pathlib import Path


def load(path):
    return json.loads(path.read_text()) if path.exists() else None


def scene_se(row, tasks):
    """The standard error of a row's mean over its scenes: episode k of every task is scene k."""
    scenes = [sum(v) / len(tasks) for v in zip(*[row[t]["d_min"] for t in tasks])]
    if len(scenes) < 2:
        return float("nan")  # undefined over one scene: no error bar is drawn
    m = sum(scenes) / len(scenes)
    return (sum((x - m) ** 2 for x in scenes) / (len(scenes) - 1) / len(scenes)) ** 0.5


def rounds_of(a, seed):
    """The rounds present for a trainer seed, in order: v2rank, v2dagger (round 1), v2dagger2, ..."""
    rounds = []
    for p in (a.out / "mpc").glob(f"{a.arch}*_seed{seed}/mpc.json"):
        variant = p.parent.name.rsplit("_seed", 1)[0]
        m = re.fullmatch(re.escape(a.arch) + r"(rank|dagger(\d*))", variant)
        if m:
            rounds.append((0 if m.group(1) == "rank" else int(m.group(2) or 1), p.parent.name))
    if not rounds:
        sys.exit(f"{a.out / 'mpc'}: no {a.arch}rank or {a.arch}daggerN models of trainer seed {seed}")
    return sorted(rounds)


def draw(ax, a, seed, base, legend):
    rounds = rounds_of(a, seed)
    xs = list(range(len(rounds)))
    runs = [load(a.out / "mpc" / name / "mpc.json") for _, name in rounds]
    evaluation = [j["rows"]["learned"] for j in runs]
    tasks = [t for t, v in evaluation[0].items() if isinstance(v, dict)]
    for k, t in enumerate(tasks):
        ax.scatter(xs, [r[t]["mean"] for r in evaluation], s=14, alpha=0.45, marker="s^v"[k % 3],
                   label=f"{t} (evaluation's scenes)")
    ax.errorbar(xs, [r["avg"] for r in evaluation], yerr=[scene_se(r, tasks) for r in evaluation], fmt="o-",
                color="black", lw=2, capsize=3,
                label=f"mean over {', '.join(tasks)} ± se over scenes: evaluation's (mpc.seed {runs[0]['seed']})")
    other_x, other_y = [], []
    for x, (_, name) in zip(xs, rounds):
        for path in [a.out / "groups" / f"mpc_{name}" / "mpc.json"] + [d / name / "mpc.json" for d in a.more]:
            j = load(path)
            if j:
                other_x.append(x)
                other_y.append(j["rows"]["learned"]["avg"])
                ax.annotate(str(j["seed"]), (x, other_y[-1]), textcoords="offset points", xytext=(5, -3), fontsize=7,
                            color="tab:gray")
    if other_x:
        ax.scatter(other_x, other_y, s=40, facecolors="none", edgecolors="tab:gray",
                   label="mean on other scenes (labelled by their mpc.seed)")
    if base:
        for row, style in (("random", "tab:red"), ("oracle_label", "tab:green")):
            if row in base["rows"] and base["rows"][row].get("avg") is not None:
                ax.axhline(base["rows"][row]["avg"], color=style, ls=":", lw=1.2, label=f"{row} (evaluation's scenes)")
    ax.axhline(0.10, color="tab:blue", ls="--", lw=1, label="target 0.10 m")
    ax.set_xticks(xs, [f"{a.arch}rank" if r == 0 else f"round {r}" for r, _ in rounds])
    ax.set_ylim(0, None)
    ax.set_title(f"trainer seed {seed}", fontsize=9)
    if legend:
        ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    ax.grid(alpha=0.3)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("png", type=Path)
    ap.add_argument("--seed", type=int, nargs="+", default=[1],
                    help="trainer seeds of the models (NAME_seedS), a panel each")
    ap.add_argument("--arch", default="v2")
    ap.add_argument("--more", type=Path, nargs="*", default=[],
                    help="folders with NAME/mpc.json of the same models on other mpc.seeds")
    a = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("steer_rounds_plot.py needs matplotlib (e.g. the virtual environment of scripts/python_env.sh)")

    base = load(a.out / "mpc" / "baselines" / "mpc.json")
    fig, axes = plt.subplots(1, len(a.seed), figsize=(7.5 * len(a.seed), 4.2), dpi=110, sharey=True,
                             squeeze=False)
    for k, (ax, seed) in enumerate(zip(axes[0], a.seed)):
        draw(ax, a, seed, base, legend=k == 0)
    axes[0][0].set_ylabel("mean d_min (m), lower is better")
    fig.suptitle("MPC steered by the learned model, DAgger rounds", fontsize=10)
    fig.tight_layout()
    fig.savefig(a.png)
    print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
