#!/usr/bin/env python3
"""The picture of experiments/robosuite: one robosuite PickPlaceCan demo and the failures branched from it,
each with its label and the predictions of the models trained on plain and on randomised product scenes
(trainer seed 0), the branch frame marked. Runs in the test virtual environment (matplotlib, h5py:
`$(bash scripts/python_env.sh)`). Usage: robosuite_figure.py OUT DEMO_GROUP PNG"""
import json
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out, parent, png = sys.argv[1], sys.argv[2], sys.argv[3]
data = f"{out}/data/robosuite_pickplacecan"
with open(f"{data}/label_report.json") as f:
    entry = next(e for e in json.load(f) if e.get("dataset_demo") == parent)
episodes = [(parent, "demo (success)")] + [(b["dataset_demo"], b["mode"]) for b in entry["branches"] if b["accepted"]]
predicted = {}
for train in ("plain", "randomized"):
    with open(f"{out}/eval/{train}_s0_on_robosuite_pickplacecan/eval.json") as f:
        predicted[train] = {e["episode"]: e["predicted"] for e in json.load(f)["episodes"]}
fig, axes = plt.subplots(1, len(episodes), figsize=(3.2 * len(episodes), 2.8), sharey=True)
with h5py.File(f"{data}/data_000.hdf5", "r") as h:
    for ax, (group, title) in zip(axes, episodes):
        g = h["data"][group]
        index = int(group.split("_")[1])
        ax.plot(g["rewards"][:], color="black", lw=2, label="label")
        ax.plot(predicted["plain"][index], color="tab:red", lw=1, label="trained on plain scenes")
        ax.plot(predicted["randomized"][index], color="tab:blue", lw=1, label="trained on randomised scenes")
        if "branch_frame" in g.attrs:
            ax.axvline(int(g.attrs["branch_frame"]), color="gray", ls="--", lw=1)
            ax.text(int(g.attrs["branch_frame"]) + 2, 0.93, "branch", color="gray", fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("frame (20 Hz)")
        ax.set_ylim(-0.02, 1.02)
axes[0].set_ylabel("reward")
axes[0].legend(fontsize=7, loc="upper left")
fig.suptitle(f"robosuite PickPlaceCan {entry['demo']} and its branches (dataset {parent})", fontsize=10)
fig.tight_layout()
fig.savefig(png, dpi=110)
print("wrote", png)
