#!/usr/bin/python3
"""Independent reader of a generated dataset: h5py (Debian's python3-h5py), not our code.
Checks the robomimic/LIBERO layout, shapes, types, per-episode attributes and the success labels.
Usage: read_dataset.py DATASET_DIR EXPECTED_EPISODES"""
import glob
import hashlib
import json
import os
import sys

import h5py
import numpy as np


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def main():
    root, expected = sys.argv[1], int(sys.argv[2])
    shards = sorted(glob.glob(os.path.join(root, "data_*.hdf5")))
    if not shards:
        fail("no data_*.hdf5 in " + root)
    episodes = 0
    for path in shards:
        with h5py.File(path, "r") as f:
            data = f["data"]
            total = 0
            for name in data:
                demo = data[name]
                episodes += 1
                T = int(demo.attrs["num_samples"])
                total += T
                for key in ("instruction", "failure_mode", "source", "seed", "config_digest", "events"):
                    if key not in demo.attrs:
                        fail(f"{name} lacks attribute {key}")
                # Strings are str (variable-length UTF-8), so comparisons need no decode().
                if demo.attrs["source"] != "mujoco" or not isinstance(demo.attrs["instruction"], str):
                    fail(f"{name} source is {demo.attrs['source']!r}")
                # The plugin that made it: its library, and that file's SHA-256 as it is on disk now.
                library = demo.attrs["mode_library"]
                if demo.attrs["mode_plugin"] != demo.attrs["failure_mode"] or not os.path.isfile(library):
                    fail(f"{name}: mode_plugin {demo.attrs['mode_plugin']!r}, mode_library {library!r}")
                with open(library, "rb") as lib:
                    if hashlib.sha256(lib.read()).hexdigest() != demo.attrs["mode_library_sha256"]:
                        fail(f"{name}: mode_library_sha256 is not the digest of {library}")
                events = json.loads(demo.attrs["events"])
                types = [e["type"] for e in events]
                for t in ("contact", "lift_off", "move_start", "place_enter", "release"):
                    if t not in types:
                        fail(f"{name} lacks event {t}: {types}")
                # The container's pose and size, the mode's notes and curve anchors (JSON): a success
                # ends in the container, so its last object position lies within the container's box.
                pose = json.loads(demo.attrs["container_pose"])
                size = np.array(json.loads(demo.attrs["container_size"]))
                if len(pose["position"]) != 3 or len(pose["quaternion_xyzw"]) != 4 or size.shape != (3,) or np.any(size <= 0):
                    fail(f"{name}: container_pose {pose} container_size {size}")
                # The shipped containers are centred on their origins: the region's centre is the origin.
                centre = np.array(json.loads(demo.attrs["container_centre"]))
                if centre.shape != (3,) or np.linalg.norm(centre - np.array(pose["position"])) > 1e-9:
                    fail(f"{name}: container_centre {centre} is not the centred container's origin {pose}")
                last = demo["obs"]["object_pos"][-1]
                if np.linalg.norm(last[:2] - centre[:2]) > 0.5 * max(size[0], size[1]):
                    fail(f"{name}: the object ends at {last}, outside the container at {pose} of size {size}")
                if not isinstance(json.loads(demo.attrs["notes"]), dict) or json.loads(demo.attrs["curve_anchors"]) != {}:
                    fail(f"{name}: notes {demo.attrs['notes']} curve_anchors {demo.attrs['curve_anchors']} (a success names no failure)")
                for cam in ("exterior", "wrist"):
                    img = demo["obs"][cam + "_image"]
                    if img.shape != (T, 224, 224, 3) or img.dtype != np.uint8:
                        fail(f"{name} {cam}_image is {img.shape} {img.dtype}")
                    if img.chunks is None or img.compression != "gzip":
                        fail(f"{name} {cam}_image is not chunked and compressed")
                actions, rewards, dones, states = demo["actions"], demo["rewards"], demo["dones"], demo["states"]
                if actions.shape != (T, 7) or rewards.shape != (T,) or dones.shape != (T,) or states.shape[0] != T:
                    fail(f"{name} shapes: actions {actions.shape} rewards {rewards.shape} dones {dones.shape}")
                if demo["actions_joint"].shape != (T, 8):
                    fail(f"{name} actions_joint {demo['actions_joint'].shape}")
                # next_obs (virtual datasets over obs) reads as obs one frame on.
                for key in demo["obs"]:
                    o, n = demo["obs"][key][()], demo["next_obs"][key][()]
                    if not (np.array_equal(n[:-1], o[1:]) and np.array_equal(n[-1], o[-1])):
                        fail(f"{name}: next_obs/{key} is not obs/{key} one frame on")
                r = rewards[()]
                if np.any(np.diff(r) < -1e-6):
                    fail(f"{name}: success rewards fall")
                if abs(r[-1] - 1.0) > 1e-6:
                    fail(f"{name}: last reward {r[-1]}")
                if np.any(np.abs(r * 1000 - np.round(r * 1000)) > 1e-3):
                    fail(f"{name}: rewards are not 3 decimals")
                if dones[-1] != 1 or dones[:-1].sum() != 0:
                    fail(f"{name}: dones")
                for key in ("robot0_joint_pos", "robot0_eef_pos", "robot0_gripper_qpos", "object_pos"):
                    if demo["obs"][key].shape[0] != T:
                        fail(f"{name} obs/{key}")
                phase = demo["phase"][()]
                if np.any(np.diff(phase.astype(int)) < 0):
                    fail(f"{name}: phases go backwards in a success")
            if int(data.attrs["total"]) != total:
                fail(f"{path}: total {data.attrs['total']} != {total}")
            masks = sorted(x.decode() for k in ("train", "valid") for x in f["mask"][k][()])
            if masks != sorted(data) or sorted(x.decode() for x in f["mask/success"][()]) != sorted(data):
                fail(f"{path}: masks {masks} do not cover {sorted(data)} once")
            if json.loads(data.attrs["env_args"])["env_name"] != "densereward/PickPlace-v0":
                fail(f"{path}: env_args {data.attrs['env_args']}")
    if episodes != expected:
        fail(f"{episodes} episodes, expected {expected}")
    stats = json.load(open(os.path.join(root, "stats.json")))
    if stats["episodes"] != expected:
        fail("stats.json episodes")
    for i in range(expected):
        for suffix in (".mp4", "_reward.png"):
            p = os.path.join(root, "previews", f"demo_{i}{suffix}")
            if not os.path.getsize(p) > 1000:
                fail("missing preview " + p)
    print(f"ok: {episodes} episodes in {len(shards)} shard(s) read with h5py")


main()
