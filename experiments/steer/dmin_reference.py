#!/usr/bin/env python3
"""What a d_min means: the TCP-object distance (the distance MPC's d_min takes its minimum of:
`obs/robot0_eef_pos` to `obs/object_pos`) at the first finger contact, at lift-off (the object leaving the table in the hand) and at its
minimum, over the success episodes of a dataset (scripted pick-and-place: the planner's grasp), per
object and over all. experiments/steer/dmin_reference.sh makes the dataset (the MPC tasks' objects
and container) and runs it.

Usage: dmin_reference.py DATASET_DIR [--json OUT.json]   (python3-h5py)"""
import argparse
import json
import statistics
import sys
from pathlib import Path

import h5py
import numpy as np


def text(v):
    return "n/a" if v is None else f"{v:.3f}"


def summary(values):
    if not values:
        return {"n": 0, "mean": None, "sd": None, "median": None, "min": None, "max": None}
    return {"n": len(values), "mean": statistics.mean(values),
            "sd": statistics.stdev(values) if len(values) > 1 else None,
            "median": statistics.median(values), "min": min(values), "max": max(values)}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dataset", type=Path)
    p.add_argument("--json", type=Path)
    a = p.parse_args()
    shards = sorted(a.dataset.glob("data_*.hdf5"))
    if not shards:
        sys.exit(f"{a.dataset}: no data_*.hdf5 shard")
    found = {}  # object -> {"contact": [...], "lift_off": [...], "min": [...]}
    missing = 0
    for shard in shards:
        with h5py.File(shard, "r") as f:
            for name, demo in f["data"].items():
                if demo.attrs.get("failure_mode") != "success":
                    continue
                appearance = json.loads(demo.attrs.get("appearance", "{}") or "{}")
                obj = appearance.get("object") or demo.attrs.get("object", "") or "?"
                d = np.linalg.norm(demo["obs/robot0_eef_pos"][()] - demo["obs/object_pos"][()], axis=1)
                events = json.loads(demo.attrs["events"])
                first = {}
                for e in events:
                    first.setdefault(e["type"], e["frame"])
                rows = found.setdefault(obj, {"contact": [], "lift_off": [], "min": []})
                rows["min"].append(float(d.min()))
                for kind in ("contact", "lift_off"):
                    if kind in first and 0 <= first[kind] < len(d):
                        rows[kind].append(float(d[first[kind]]))
                    elif kind == "contact":
                        missing += 1
    if not found:
        sys.exit(f"{a.dataset}: no success episode")
    everything = {k: [v for rows in found.values() for v in rows[k]] for k in ("contact", "lift_off", "min")}
    result = {name: {k: summary(v) for k, v in rows.items()} for name, rows in sorted(found.items())}
    result["all"] = {k: summary(v) for k, v in everything.items()}
    print(f"TCP-object distance (m) in {result['all']['min']['n']} scripted success episodes of {a.dataset} "
          f"(mean ± sd, median, [min, max]):\n")
    print("| object | episodes | at first contact | at lift-off | minimum over the episode |")
    print("|---|---|---|---|---|")
    for name, rows in result.items():
        cells = []
        for k in ("contact", "lift_off", "min"):
            s = rows[k]
            cells.append("n/a" if not s["n"] else f"{text(s['mean'])} ± {text(s['sd'])}, {text(s['median'])}, "
                         f"[{text(s['min'])}, {text(s['max'])}]")
        print(f"| {name} | {rows['min']['n']} | " + " | ".join(cells) + " |")
    if missing:
        print(f"\n{missing} success episode(s) have no contact event (left out of that column).")
    if a.json:
        a.json.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
