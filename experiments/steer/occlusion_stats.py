#!/usr/bin/env python3
"""What a scorer's occlusion maps rest on: over the group_K.json files `densereward explain` wrote
(its --group maps of a recording made by `mpc --record-groups`, which records where each
candidate's frames show the target object and the container), per camera and candidate kind
("chosen", the scorer's highest, the best label; a map drawn for several counts once):

- maps: the maps with the body in its frame (its disc overlapping at least one patch);
- top-K: the maps whose strongest patch on the body is among the K strongest of the map (rank <= K;
  a patch on it that does not lower the score ranks nowhere);
- median rank of the strongest patch on the body (maps where one lowers the score);
- share of the drop: the body's share of the map's positive drop, mean over maps (se over maps).

    occlusion_stats.py EXPLAIN_DIR... [--top 5] [--json OUT.json]

Prints a Markdown table. Exit status 1 when the files hold no map with a region (an explain run of
a recording made before regions were recorded: there is nothing to count).
"""
import argparse
import glob
import json
import math
import os
import statistics
import sys


def maps_of(dirs):
    for d in dirs:
        files = sorted(glob.glob(os.path.join(d, "group_*.json")))
        if not files:
            raise SystemExit(f"{d}: no group_*.json (run `densereward explain GROUPS --group K --scorer S --out {d}`)")
        for f in files:
            with open(f) as fh:
                try:
                    g = json.load(fh)
                except json.JSONDecodeError as e:
                    raise SystemExit(f"{f}: not JSON ({e})")
            for m in g.get("maps", []):
                yield f, g, m


def summarise(dirs, top):
    rows = {}
    for f, g, m in maps_of(dirs):
        for body in ("object", "container"):
            r = m.get(body + "_region")
            if r is None or r["patches"] == 0:  # behind the camera, or its disc outside the frame
                continue
            key = (m["camera"], body)
            row = rows.setdefault(key, {"maps": 0, "top": 0, "ranks": [], "shares": [], "groups": set()})
            row["maps"] += 1
            row["groups"].add((f, g["group"]))
            if r["best_rank"] is not None:
                row["ranks"].append(r["best_rank"])
                row["top"] += r["best_rank"] <= top
            if r["positive_share"] is not None:
                row["shares"].append(r["positive_share"])
    out = []
    for (camera, body), row in sorted(rows.items()):
        shares = row["shares"]
        mean = statistics.fmean(shares) if shares else None
        se = statistics.stdev(shares) / math.sqrt(len(shares)) if len(shares) > 1 else None
        out.append({"camera": camera, "body": body, "maps": row["maps"], "groups": len(row["groups"]),
                    "top": row["top"], "median_rank": statistics.median(row["ranks"]) if row["ranks"] else None,
                    "ranked_maps": len(row["ranks"]), "share_mean": mean, "share_se": se, "share_maps": len(shares)})
    return out


def text(v, digits=2):
    return "n/a" if v is None else f"{v:.{digits}f}"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+", help="explain output folders (their group_*.json)")
    p.add_argument("--top", type=int, default=5)
    p.add_argument("--json", help="also write the rows as JSON here")
    a = p.parse_args()
    rows = summarise(a.dirs, a.top)
    if not rows:
        print("no map with an object or container region: the recording predates regions "
              "(record it again with this release's `mpc --record-groups`)", file=sys.stderr)
        return 1
    print(f"| camera | body | maps (groups) | strongest patch on it in the top {a.top} | median rank | "
          f"share of the drop, mean ± se over maps |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        share = "n/a" if r["share_mean"] is None else (
            f"{100 * r['share_mean']:.0f}%" + ("" if r["share_se"] is None else f" ± {100 * r['share_se']:.0f}%") +
            f" ({r['share_maps']} maps)")
        print(f"| {r['camera']} | {r['body']} | {r['maps']} ({r['groups']}) | {r['top']} of {r['maps']} | "
              f"{text(r['median_rank'], 1)} | {share} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"top": a.top, "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
