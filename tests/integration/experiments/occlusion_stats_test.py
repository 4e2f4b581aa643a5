#!/usr/bin/python3
"""experiments/steer/occlusion_stats.py on explain files of known content: the top-K count, the
median rank over the maps where a patch on the body lowers the score, the mean share with its se,
maps without a region left out, and an explain folder holding no region refused (exit 1).

Usage: occlusion_stats_test.py SOURCE_DIR WORK_DIR"""
import json
import os
import subprocess
import sys

src, work = sys.argv[1], sys.argv[2]
script = os.path.join(src, "experiments", "steer", "occlusion_stats.py")
os.makedirs(work, exist_ok=True)


def region(rank, share):
    return {"x": 10.0, "y": 12.0, "radius": 3.0, "best_rank": rank, "patches": 4, "scored_patches": 121,
            "positive_share": share}


def write(folder, groups):
    os.makedirs(folder, exist_ok=True)
    for k, maps in groups.items():
        with open(os.path.join(folder, f"group_{k}.json"), "w") as f:
            json.dump({"group": k, "maps": maps}, f)


# Exterior container ranks 1, 3, 9 and unranked; shares 0.5, 0.25, 0.0 and none; the object's
# region missing (behind the camera) in one map; the wrist camera one map with the object, one with
# neither body in its frame.
a = os.path.join(work, "a")
write(a, {
    0: [{"camera": "exterior", "candidate": 0, "object_region": region(2, 0.2), "container_region": region(1, 0.5)},
        {"camera": "wrist", "candidate": 0, "object_region": region(1, 0.9), "container_region": None},
        {"camera": "wrist", "candidate": 1, "object_region": region(None, 0.0) | {"patches": 0},  # out of the frame
         "container_region": region(None, 0.0) | {"patches": 0, "y": -20.0}}],
    1: [{"camera": "exterior", "candidate": 3, "object_region": None, "container_region": region(3, 0.25)}],
})
b = os.path.join(work, "b")
write(b, {
    7: [{"camera": "exterior", "candidate": 1, "object_region": region(7, 0.1), "container_region": region(9, 0.0)},
        {"camera": "exterior", "candidate": 2, "object_region": region(None, None),
         "container_region": region(None, None)}],
})
out = subprocess.run([sys.executable, script, a, b, "--top", "3", "--json", os.path.join(work, "o.json")],
                     capture_output=True, text=True)
assert out.returncode == 0, out.stderr
rows = {(r["camera"], r["body"]): r for r in json.load(open(os.path.join(work, "o.json")))["rows"]}
c = rows[("exterior", "container")]
assert (c["maps"], c["groups"], c["top"], c["ranked_maps"], c["median_rank"]) == (4, 3, 2, 3, 3), c
assert abs(c["share_mean"] - 0.25) < 1e-12 and c["share_maps"] == 3, c
assert abs(c["share_se"] - 0.25 / 3 ** 0.5) < 1e-12, c  # sd of 0.5, 0.25, 0 is 0.25
o = rows[("exterior", "object")]
assert (o["maps"], o["top"], o["median_rank"]) == (3, 1, 4.5), o
w = rows[("wrist", "object")]
assert (w["maps"], w["top"], w["share_se"]) == (1, 1, None), w
assert ("wrist", "container") not in rows
assert "| exterior | container | 4 (3) | 2 of 4 | 3.0 | 25% ± 14% (3 maps) |" in out.stdout, out.stdout

# Maps of a recording made before regions: nothing to count.
old = os.path.join(work, "old")
write(old, {0: [{"camera": "exterior", "candidate": 0}]})
out = subprocess.run([sys.executable, script, old], capture_output=True, text=True)
assert out.returncode == 1 and "predates regions" in out.stderr, (out.returncode, out.stderr)
# A folder without explain files is named.
empty = os.path.join(work, "empty")
os.makedirs(empty, exist_ok=True)
out = subprocess.run([sys.executable, script, empty], capture_output=True, text=True)
assert out.returncode != 0 and "empty: no group_*.json" in out.stderr, out.stderr
print("occlusion_stats: ok")
