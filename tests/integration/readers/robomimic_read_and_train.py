"""A product dataset in robomimic 0.3.0, as a robomimic user would take it (run inside the test
virtual environment, tests/python/requirements.txt):

  1. h5py: string attributes are str, env_args is robomimic's environment metadata with the action
     convention, the masks are the seeded split and the modes, next_obs is obs one frame on,
     actions are end-effector deltas in [-1, 1] with a +-1 gripper;
  2. robomimic's SequenceDataset with its defaults (load_next_obs=True) over the train mask;
  3. robomimic's train.py with the default BC config (low-dim obs, then images) for one epoch.

Usage: robomimic_read_and_train.py DATASET_DIR WORK_DIR
"""
import glob
import json
import os
import subprocess
import sys

import h5py
import numpy as np


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def check_file(path, split):
    with h5py.File(path, "r") as f:
        data = f["data"]
        env = json.loads(data.attrs["env_args"])
        if not isinstance(data.attrs["env_args"], str):
            fail("env_args is not a str")
        for key in ("env_name", "type", "env_kwargs"):
            if key not in env:
                fail(f"env_args lacks {key}: {env}")
        controller = env["env_kwargs"]["controller_configs"]
        if controller["output_max"] != [0.05, 0.05, 0.05, 0.5, 0.5, 0.5] or controller["type"] != "OSC_POSE":
            fail(f"controller {controller}")
        if data.attrs["image_convention"] != "opencv":
            fail(f"image_convention {data.attrs['image_convention']}")
        demos = sorted(data)
        train = sorted(x.decode() for x in f["mask/train"][()])
        valid = sorted(x.decode() for x in f["mask/valid"][()])
        if sorted(train + valid) != demos or set(train) & set(valid):
            fail(f"masks train {train} valid {valid} do not split {demos}")
        if valid != sorted(f"demo_{i}" for i in split["test"] if f"demo_{i}" in demos):
            fail(f"mask/valid {valid} is not the test side of split.json {split}")
        by_mode = {}
        for name in demos:
            demo = data[name]
            mode = demo.attrs["failure_mode"]
            if not isinstance(mode, str) or not isinstance(demo.attrs["instruction"], str):
                fail(f"{name}: string attributes are {type(mode)}, not str")
            by_mode.setdefault(mode, []).append(name)
            T = int(demo.attrs["num_samples"])
            for key in demo["obs"]:
                obs, nxt = demo["obs"][key][()], demo["next_obs"][key][()]
                if nxt.shape != obs.shape or not np.array_equal(nxt[:-1], obs[1:]) or not np.array_equal(nxt[-1], obs[-1]):
                    fail(f"{name}: next_obs/{key} is not obs/{key} one frame on")
            a = demo["actions"][()]
            if a.shape != (T, 7) or np.abs(a).max() > 1.0 + 1e-6:
                fail(f"{name}: actions {a.shape}, max |a| {np.abs(a).max()}")
            if not set(np.unique(a[:, 6])) <= {-1.0, 1.0}:
                fail(f"{name}: gripper actions {np.unique(a[:, 6])}")
            # The translation part is the end effector's motion over the next frame / 0.05 m.
            eef = demo["obs"]["robot0_eef_pos"][()]
            expected = np.clip((eef[1:] - eef[:-1]) / 0.05, -1, 1)
            if np.abs(a[:-1, :3] - expected).max() > 1e-4:
                fail(f"{name}: actions[:, :3] differ from the eef motion by {np.abs(a[:-1, :3] - expected).max()}")
            if demo["actions_joint"].shape[0] != T:
                fail(f"{name}: actions_joint {demo['actions_joint'].shape}")
            if demo["obs"]["object"].shape != (T, 10):
                fail(f"{name}: obs/object {demo['obs']['object'].shape}")
        for mode, names in by_mode.items():
            if sorted(x.decode() for x in f[f"mask/{mode}"][()]) != names:
                fail(f"mask/{mode} is not the {mode} episodes {names}")
        return by_mode


def sequence_dataset(path):
    import robomimic.utils.obs_utils as ObsUtils
    from robomimic.config import config_factory
    from robomimic.utils.dataset import SequenceDataset

    config = config_factory("bc")
    low_dim = list(config.observation.modalities.obs.low_dim)
    ObsUtils.initialize_obs_utils_with_obs_specs({"obs": {"low_dim": low_dim, "rgb": []}})
    ds = SequenceDataset(hdf5_path=path, obs_keys=low_dim, dataset_keys=config.train.dataset_keys,
                         filter_by_attribute="train")
    item = ds[0]
    if item["actions"].shape != (1, 7) or set(item["next_obs"]) != set(low_dim):
        fail(f"SequenceDataset item: actions {item['actions'].shape}, next_obs {sorted(item['next_obs'])}")
    print(f"SequenceDataset: {len(ds)} samples of the train mask, obs {low_dim}")


def train(path, work, name, rgb):
    from robomimic.config import config_factory

    config = config_factory("bc")
    # What a user sets: the data, where results go, one epoch. Rollouts (on by default) need an
    # environment robomimic can build from env_args; the product's Gym environment is not
    # registered for robomimic's `gym` yet, so they are off.
    config.train.data = path
    config.train.output_dir = os.path.join(work, "robomimic_" + name)
    config.train.num_epochs = 1
    config.experiment.name = name
    config.experiment.rollout.enabled = False
    config.experiment.save.epochs = [1]  # keep the one epoch's model, to load it below
    if rgb:
        # Images: the cameras' keys, and a short epoch (a ResNet-18 per camera on one CPU core).
        config.observation.modalities.obs.rgb = rgb
        config.train.hdf5_cache_mode = "low_dim"
        config.train.batch_size = 8
        config.experiment.epoch_every_n_steps = 3
    cfg = os.path.join(work, name + ".json")
    with open(cfg, "w") as f:
        f.write(config.dump())
    log = os.path.join(work, name + ".log")
    with open(log, "w") as out:
        r = subprocess.run([sys.executable, "-m", "robomimic.scripts.train", "--config", cfg],
                           stdout=out, stderr=subprocess.STDOUT, timeout=1200)
    text = open(log).read()
    if r.returncode != 0 or "Train Epoch 1" not in text:
        print(text[-4000:])
        fail(f"robomimic train.py ({name}) exited {r.returncode}")
    models = glob.glob(os.path.join(work, "robomimic_" + name, name, "*", "models", "*.pth"))
    if not models:
        fail(f"train.py ({name}) saved no model")
    # The trained policy, loaded as robomimic loads one for a rollout, acts on a dataset frame
    # (processed as robomimic's environment wrappers process observations: images to CHW floats)
    # with a 7-D action in [-1, 1].
    import robomimic.utils.file_utils as FileUtils
    import robomimic.utils.obs_utils as ObsUtils
    policy, _ = FileUtils.policy_from_checkpoint(ckpt_path=models[0], device="cpu")
    policy.start_episode()
    with h5py.File(path, "r") as f:
        obs = f["data/demo_0/obs"]
        keys = list(config.observation.modalities.obs.low_dim) + list(rgb or [])
        frame = ObsUtils.process_obs_dict({k: obs[k][0] for k in keys})
    action = policy(ob=frame)
    if action.shape != (7,) or np.abs(action).max() > 1.0 + 1e-6:
        fail(f"the {name} policy's action {action}")
    print(f"train.py {name}: one epoch, saved {os.path.basename(models[0])}; its policy acts: {np.round(action, 3)}")


def main():
    root, work = sys.argv[1], sys.argv[2]
    shards = sorted(glob.glob(os.path.join(root, "data_*.hdf5")))
    if len(shards) != 1:
        fail(f"expected one shard in {root}, found {shards}")
    # The split the product's own train/eval use, drawn now if the dataset has none yet.
    split_file = os.path.join(root, "split.json")
    if not os.path.exists(split_file):
        fail("split.json is missing (the test draws it with `densereward eval --split test` first)")
    split = json.load(open(split_file))
    by_mode = check_file(shards[0], split)
    print("h5py: attributes, env_args, masks, next_obs and actions as robomimic expects;", dict(sorted(
        (m, len(n)) for m, n in by_mode.items())))
    sequence_dataset(shards[0])
    train(shards[0], work, "bc_low_dim", None)
    train(shards[0], work, "bc_image", ["exterior_image", "wrist_image"])
    print("robomimic: ok")


main()
