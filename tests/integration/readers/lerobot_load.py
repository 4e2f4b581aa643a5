"""The `export lerobot` output loaded by LeRobot 0.4.4's own LeRobotDataset (and its RA-BC progress
reader), compared with the HDF5 episodes it came from: every frame found, decoded video frames equal
to the stored frames within codec tolerance, rewards and progress equal to the labels, tasks equal to
the instructions, the product's columns and per-episode metadata present.

Usage: lerobot_load.py DATASET_DIR LEROBOT_DIR
"""
import glob
import json
import os
import sys

import h5py
import numpy as np


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def main():
    source, root = sys.argv[1], sys.argv[2]
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("densereward/pick_place", root=root)
    episodes = []
    for shard in sorted(glob.glob(os.path.join(source, "data_*.hdf5"))):
        f = h5py.File(shard, "r")
        episodes += [(int(n.split("_")[1]), f["data"][n]) for n in f["data"]]
    episodes.sort(key=lambda e: e[0])
    frames = sum(int(g.attrs["num_samples"]) for _, g in episodes)
    if ds.num_episodes != len(episodes) or ds.num_frames != frames or len(ds) != frames:
        fail(f"LeRobotDataset has {ds.num_episodes} episodes / {len(ds)} frames, the dataset {len(episodes)} / {frames}")
    info = json.load(open(os.path.join(root, "meta", "info.json")))
    if info["codebase_version"] != "v3.0" or info["fps"] != 20:
        fail(f"info.json {info['codebase_version']} at {info['fps']} fps")
    cameras = sorted(k for k in ds.meta.video_keys)
    if cameras != ["observation.images.exterior", "observation.images.wrist"]:
        fail(f"video keys {cameras}")
    meta = ds.meta.episodes
    worst = 0.0
    index = 0
    for episode_index, (_, g) in enumerate(episodes):
        T = int(g.attrs["num_samples"])
        rewards, progress = g["rewards"][()], g["progress"][()]
        if meta[episode_index]["failure_mode"] != g.attrs["failure_mode"] or meta[episode_index]["seed"] != int(g.attrs["seed"]):
            fail(f"episode {episode_index}: metadata {meta[episode_index]['failure_mode']} {meta[episode_index]['seed']}")
        if meta[episode_index]["success"] != (g.attrs["failure_mode"] == "success"):
            fail(f"episode {episode_index}: success flag")
        for t in range(T):  # every frame, each camera's decoded from its video
            item = ds[index + t]
            if int(item["episode_index"]) != episode_index or int(item["frame_index"]) != t:
                fail(f"item {index + t} is episode {int(item['episode_index'])} frame {int(item['frame_index'])}")
            if abs(float(item["next.reward"]) - float(rewards[t])) > 1e-6 or abs(float(item["progress"]) - float(progress[t])) > 1e-6:
                fail(f"episode {episode_index} frame {t}: reward {float(item['next.reward'])} vs {rewards[t]}")
            if item["task"] != g.attrs["instruction"]:
                fail(f"episode {episode_index}: task {item['task']!r} vs {g.attrs['instruction']!r}")
            if item["failure_mode"] != g.attrs["failure_mode"] or bool(item["next.done"]) != (t == T - 1):
                fail(f"episode {episode_index} frame {t}: failure_mode {item['failure_mode']} done {item['next.done']}")
            if not np.allclose(item["action"].numpy(), g["actions"][t], atol=1e-6):
                fail(f"episode {episode_index} frame {t}: action")
            for cam in ("exterior", "wrist"):
                decoded = (item[f"observation.images.{cam}"].numpy().transpose(1, 2, 0) * 255.0)
                stored = g["obs"][cam + "_image"][t].astype(np.float64)
                if decoded.shape != stored.shape:
                    fail(f"{cam} frame shape {decoded.shape} vs {stored.shape}")
                err = np.abs(decoded - stored).mean()
                worst = max(worst, err)
                if err > 6.0:
                    fail(f"episode {episode_index} frame {t} {cam}: mean abs difference {err:.2f} of 255")
        index += T
    # The dense label as the per-frame progress file LeRobot's RA-BC weighting reads.
    from lerobot.utils.rabc import RABCWeights

    weights = RABCWeights(os.path.join(root, "sarm_progress.parquet"), chunk_size=5, device="cpu")
    if len(weights.progress_lookup) != frames:
        fail(f"RA-BC read {len(weights.progress_lookup)} progress values of {frames} frames")
    first = episodes[0][1]
    if abs(weights.progress_lookup[int(first.attrs["num_samples"]) - 1] - float(first["rewards"][-1])) > 1e-6:
        fail("RA-BC progress differs from the label")
    print(f"LeRobotDataset: {ds.num_episodes} episodes, {len(ds)} frames, {len(ds.meta.tasks)} tasks; labels equal; "
          f"decoded frames within {worst:.2f}/255 (mean abs) of the stored ones; RA-BC reads the progress")


main()
