#!/usr/bin/python3
"""The README's picture: for one episode each of success, fall and recover from the main job's
dataset, the exterior camera at the episode's fault (or its middle) and the episode's reward plot.

    bash scripts/main_job.sh && /usr/bin/python3 docs/images/make_overview.py out/dataset docs/images/overview.png
"""
import glob
import json
import os
import sys

import h5py
import numpy as np
from PIL import Image, ImageDraw

dataset, out = sys.argv[1], sys.argv[2]
wanted = ["success", "fall", "recover"]
rows = []
for path in sorted(glob.glob(os.path.join(dataset, "data_*.hdf5"))):
    with h5py.File(path) as f:
        for name in sorted(f["data"], key=lambda n: int(n.split("_")[1])):
            demo = f["data"][name]
            mode = demo.attrs["failure_mode"]
            if mode not in wanted or any(r[0] == mode for r in rows):
                continue
            anchors = json.loads(demo.attrs["curve_anchors"])
            frames = demo["obs/exterior_image"]
            at = anchors.get("failure", anchors.get("dip_start", frames.shape[0] // 2))
            frame = Image.fromarray(np.asarray(frames[min(at, frames.shape[0] - 1)]))
            plot = Image.open(os.path.join(dataset, "previews", name + "_reward.png")).convert("RGB")
            rows.append((mode, demo.attrs["instruction"], frame, plot))
rows.sort(key=lambda r: wanted.index(r[0]))
if len(rows) != len(wanted):
    sys.exit(f"{dataset}: expected an episode of each of {wanted}, found {[r[0] for r in rows]}")
side = 200
width = side + 8 + max(r[3].width for r in rows)
height = sum(max(side, r[3].height) + 8 for r in rows)
canvas = Image.new("RGB", (width, height), "white")
draw = ImageDraw.Draw(canvas)
y = 0
for mode, instruction, frame, plot in rows:
    canvas.paste(frame.resize((side, side)), (0, y))
    canvas.paste(plot, (side + 8, y + (max(side, plot.height) - plot.height) // 2))
    draw.rectangle((0, y + side - 16, 8 * len(mode) + 8, y + side), fill="black")
    draw.text((4, y + side - 14), mode, fill="white")
    y += max(side, plot.height) + 8
canvas.save(out)
print(f"wrote {out}: {', '.join(r[0] for r in rows)}")
