#!/usr/bin/env python3
"""A DenseReward dataset as a LeRobot v3.0 dataset, laid out as LeRobot 0.4's own writer lays one
out (read back by lerobot.datasets.lerobot_dataset.LeRobotDataset in the test suite):

  meta/info.json                      codebase_version v3.0, fps, features, totals, chunk size,
                                      file-size caps, path templates, splits
  meta/stats.json                     per feature min/max/mean/std/count and q01..q99
  meta/tasks.parquet                  the instructions, task_index by task
  meta/episodes/chunk-*/file-*.parquet  per episode: tasks, length, where its rows and video
                                      frames are, its stats, and the product's failure_mode,
                                      success, seed, source, object, container
  data/chunk-*/file-*.parquet         per frame: observation.state, observation.environment_state,
                                      action (robomimic's 7-D end-effector deltas), action.joint,
                                      timestamp, frame_index, episode_index, index, task_index,
                                      next.reward (r_t), next.done, next.success, progress,
                                      phase, failure_mode, source
  videos/observation.images.<camera>/chunk-*/file-*.mp4   H.264 (yuv420p), episodes one after another
  sarm_progress.parquet               the dense label per frame (progress_dense, progress_sparse:
                                      the same r_t), the file LeRobot's RA-BC weighting reads

Parquet is written with pyarrow and video with PyAV (both wheels LeRobot itself installs): Debian 12
has no Arrow, and these are the implementations LeRobot reads with. `densereward export lerobot`
runs this tool; it can be run by hand too:

  lerobot_export.py DATASET_DIR --out DIR [--episodes 0,3,7] [--repo-id NAME] [--crf 18]
"""
import argparse
import glob
import json
import os
import shutil
import sys
import time
import zlib

# Exit status 3 (and no traceback) when this interpreter lacks a module the export needs:
# `densereward export lerobot` reports it with the interpreter's name and the package extra.
MISSING_MODULES_EXIT = 3
DAMAGED_EXIT = 4  # an episode does not match its checksums: named on stderr, nothing written
try:
    import av
    import h5py
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq
except ImportError as e:
    print(f"lerobot_export.py: {sys.executable} cannot import {e.name or e}: the export needs pyarrow, av (PyAV), "
          "h5py and numpy (pip install 'densereward[lerobot]', or pip install pyarrow av h5py numpy)", file=sys.stderr)
    sys.exit(MISSING_MODULES_EXIT)

CHUNK_SIZE = 1000  # files per chunk, LeRobot's default
DATA_FILE_MB = 100  # LeRobot's default caps per file
VIDEO_FILE_MB = 200
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
DEFAULT_FEATURES = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}


# The arrays the export reads, by their names in part_checksums (each array's CRC-32 as written).
CHECKED = ("actions", "actions_joint", "rewards", "progress", "phase", "obs/robot0_joint_pos", "obs/robot0_gripper_qpos",
           "obs/robot0_eef_pos", "obs/robot0_eef_quat", "obs/object_pos", "obs/object_quat")


def damage_of(group, frames_of):
    """What is wrong with an episode group, or None: an array it reads that does not match its CRC
    (episodes written before part_checksums was stored are not checked here; their labels were
    range-checked by `densereward export lerobot`)."""
    if "part_checksums" not in group.attrs:
        return None
    parts = json.loads(text(group.attrs["part_checksums"]))
    arrays = {name: group[name][()] for name in CHECKED if name in parts and name in group}
    arrays.update({f"obs/{cam}_image": frames for cam, frames in frames_of.items()})
    for name, array in arrays.items():
        if name in parts and f"{zlib.crc32(memoryview(np.ascontiguousarray(array)).cast('B')):08x}" != parts[name]:
            return f"'{name}' does not match its checksum (changed or damaged since it was written)"
    return None


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def chunk_file(n):
    return n // CHUNK_SIZE, n % CHUNK_SIZE


def stats_of(values):
    """LeRobot's per-feature statistics of an (N, ...) array over its first axis."""
    v = np.asarray(values)
    if v.dtype == bool:
        as_float = v.astype(np.float64)
        out = {"min": v.min(axis=0), "max": v.max(axis=0), "mean": as_float.mean(axis=0), "std": as_float.std(axis=0)}
        q = np.quantile(as_float, QUANTILES, axis=0)
    else:
        f = v.astype(np.float64)
        out = {"min": v.min(axis=0), "max": v.max(axis=0), "mean": f.mean(axis=0), "std": f.std(axis=0)}
        q = np.quantile(f, QUANTILES, axis=0)
    out["count"] = np.array([len(v)])
    for name, row in zip(("q01", "q10", "q50", "q90", "q99"), q):
        out[name] = row
    return out


def image_stats(frames, step=5):
    """Per-channel statistics of frames scaled to [0, 1], shape (3, 1, 1), as LeRobot keeps them (of
    every `step`-th frame, as LeRobot samples frames for them). From a 256-bin histogram per
    channel: exact for 8-bit pixels, and ten times faster than sorting them; quantiles are the
    nearest pixel value at or above the rank."""
    x = frames[::step]
    levels = np.arange(256, dtype=np.float64) / 255.0
    out = {k: np.zeros(3) for k in ("min", "max", "mean", "std", "q01", "q10", "q50", "q90", "q99")}
    for c in range(3):
        counts = np.bincount(x[..., c].ravel(), minlength=256).astype(np.float64)
        n = counts.sum()
        present = np.nonzero(counts)[0]
        mean = (counts * levels).sum() / n
        out["min"][c], out["max"][c] = levels[present[0]], levels[present[-1]]
        out["mean"][c] = mean
        out["std"][c] = np.sqrt((counts * (levels - mean) ** 2).sum() / n)
        cumulative = np.cumsum(counts) / n
        for name, q in zip(("q01", "q10", "q50", "q90", "q99"), QUANTILES):
            out[name][c] = levels[min(255, int(np.searchsorted(cumulative, q)))]
    out = {k: v.reshape(3, 1, 1) for k, v in out.items()}
    out["count"] = np.array([x.shape[0]])
    return out


def merge_stats(parts):
    """Dataset statistics from per-episode ones: exact min/max/mean/std, count-weighted quantiles
    (LeRobot aggregates its episodes' quantiles the same way)."""
    counts = np.array([p["count"][0] for p in parts], dtype=np.float64)
    w = counts / counts.sum()
    shape = np.asarray(parts[0]["mean"]).shape
    wb = w.reshape((-1,) + (1,) * len(shape))
    means = np.stack([np.asarray(p["mean"], dtype=np.float64) for p in parts])
    mean = (wb * means).sum(axis=0)
    var = (wb * (np.stack([np.asarray(p["std"], dtype=np.float64) for p in parts]) ** 2 + (means - mean) ** 2)).sum(axis=0)
    out = {"min": np.min(np.stack([p["min"] for p in parts]), axis=0), "max": np.max(np.stack([p["max"] for p in parts]), axis=0),
           "mean": mean, "std": np.sqrt(var), "count": np.array([int(counts.sum())])}
    for name in ("q01", "q10", "q50", "q90", "q99"):
        out[name] = (wb * np.stack([np.asarray(p[name], dtype=np.float64) for p in parts])).sum(axis=0)
    return out


def jsonable(stats):
    return {k: np.asarray(v).tolist() for k, v in stats.items()}


class VideoFiles:
    """The mp4 files of one camera: episodes appended one after another, a new file when the cap
    is reached. Frame i of a file has pts i at 1/fps, so an episode's frames are at
    from_timestamp + frame_index / fps."""

    def __init__(self, root, key, fps, size, crf):
        self.root, self.key, self.fps, self.size, self.crf = root, key, fps, size, crf
        self.file_number, self.container, self.frames_in_file = -1, None, 0

    def path(self):
        c, f = chunk_file(self.file_number)
        return os.path.join(self.root, "videos", self.key, f"chunk-{c:03d}", f"file-{f:03d}.mp4")

    def open_next(self):
        self.close()
        self.file_number += 1
        os.makedirs(os.path.dirname(self.path()), exist_ok=True)
        self.container = av.open(self.path(), "w")
        # A key frame every 2 frames (LeRobot's g=2): decoding any frame reads at most one more.
        s = self.container.add_stream("libx264", self.fps,
                                      options={"crf": str(self.crf), "g": "2", "preset": "ultrafast"})
        s.width, s.height = self.size[1], self.size[0]
        s.pix_fmt = "yuv420p"
        self.stream = s
        self.frames_in_file = 0

    def add_episode(self, frames):
        if self.container is None or os.path.getsize(self.path()) > VIDEO_FILE_MB * 1024 * 1024:
            self.open_next()
        start = self.frames_in_file
        for image in frames:
            frame = av.VideoFrame.from_ndarray(image, format="rgb24")
            frame.pts = self.frames_in_file
            for packet in self.stream.encode(frame):
                self.container.mux(packet)
            self.frames_in_file += 1
        c, f = chunk_file(self.file_number)
        return {f"videos/{self.key}/chunk_index": c, f"videos/{self.key}/file_index": f,
                f"videos/{self.key}/from_timestamp": start / self.fps,
                f"videos/{self.key}/to_timestamp": self.frames_in_file / self.fps}

    def close(self):
        if self.container is not None:
            for packet in self.stream.encode():
                self.container.mux(packet)
            self.container.close()
            self.container = None


def episodes_of(root, wanted):
    shards = sorted(glob.glob(os.path.join(root, "data_*.hdf5")))
    if not shards:
        sys.exit(f"error: '{root}' is not a DenseReward dataset (no data_*.hdf5 shards)")
    found = []
    for shard in shards:
        with h5py.File(shard, "r") as f:
            for name in f["data"]:
                index = int(name.split("_")[1])
                if wanted is None or index in wanted:
                    found.append((index, shard, name))
    return sorted(found)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dataset")
    parser.add_argument("--out", required=True)
    parser.add_argument("--episodes", help="comma-separated episode indices (default: all)")
    parser.add_argument("--repo-id", default="densereward/pick_place")
    parser.add_argument("--crf", type=int, default=18, help="H.264 quality (lower is closer to the frames)")
    parser.add_argument("--overwrite", action="store_true")
    parser.add_argument("--skip-damaged", action="store_true",
                        help="leave out (and name) an episode whose arrays do not match their checksums")
    a = parser.parse_args()
    wanted = None if not a.episodes else {int(x) for x in a.episodes.split(",") if x}
    episodes = episodes_of(a.dataset, wanted)
    if not episodes:
        sys.exit("error: no episode to export")
    if os.path.exists(a.out):
        if not a.overwrite and os.listdir(a.out):
            sys.exit(f"error: '{a.out}' is not empty; choose another --out or pass --overwrite")
        shutil.rmtree(a.out)
    started = time.time()
    tmp = a.out.rstrip("/") + ".partial"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)

    with h5py.File(episodes[0][1], "r") as f:
        first = f["data"][episodes[0][2]]
        cameras = sorted(k[: -len("_image")] for k in first["obs"] if k.endswith("_image"))
        dof = first["obs/robot0_joint_pos"].shape[1]
        fps = round(1.0 / float(first.attrs.get("frame_dt", 0.05)))
        sizes = {c: first["obs"][c + "_image"].shape[1:3] for c in cameras}
    joints = [f"joint_{i}" for i in range(dof)]
    features = {
        "observation.state": {"dtype": "float32", "shape": [dof + 8],
                              "names": joints + ["gripper_opening", "eef_x", "eef_y", "eef_z", "eef_qx", "eef_qy", "eef_qz", "eef_qw"]},
        "observation.environment_state": {"dtype": "float32", "shape": [7],
                                          "names": ["object_x", "object_y", "object_z", "object_qx", "object_qy", "object_qz", "object_qw"]},
        "action": {"dtype": "float32", "shape": [7], "names": ["dx", "dy", "dz", "drx", "dry", "drz", "gripper"]},
        "action.joint": {"dtype": "float32", "shape": [dof + 1], "names": joints + ["gripper_opening"]},
    }
    for c in cameras:
        h, w = sizes[c]
        features[f"observation.images.{c}"] = {
            "dtype": "video", "shape": [int(h), int(w), 3], "names": ["height", "width", "channels"],
            "info": {"video.height": int(h), "video.width": int(w), "video.codec": "h264", "video.pix_fmt": "yuv420p",
                     "video.is_depth_map": False, "video.fps": fps, "video.channels": 3, "has_audio": False}}
    features.update({
        "next.reward": {"dtype": "float32", "shape": [1], "names": None},
        "next.done": {"dtype": "bool", "shape": [1], "names": None},
        "next.success": {"dtype": "bool", "shape": [1], "names": None},
        "progress": {"dtype": "float32", "shape": [1], "names": None},
        "phase": {"dtype": "int64", "shape": [1], "names": None},
        "failure_mode": {"dtype": "string", "shape": [1], "names": None},
        "source": {"dtype": "string", "shape": [1], "names": None},
    })
    features.update(DEFAULT_FEATURES)
    numeric = [k for k, v in features.items() if v["dtype"] not in ("video", "string")]

    videos = {c: VideoFiles(tmp, f"observation.images.{c}", fps, sizes[c], a.crf) for c in cameras}
    tasks, episode_rows, all_stats, progress_rows = {}, [], [], []
    data_rows, data_file, data_bytes = [], 0, 0
    index = 0

    def flush_data():
        nonlocal data_rows, data_bytes
        if not data_rows:
            return
        table = pa.concat_tables(data_rows)
        c, fn = chunk_file(data_file)
        path = os.path.join(tmp, "data", f"chunk-{c:03d}", f"file-{fn:03d}.parquet")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        pq.write_table(table, path)
        data_rows, data_bytes = [], 0

    episode_index = -1
    for source_index, shard, name in episodes:
        with h5py.File(shard, "r") as f:
            g = f["data"][name]
            obs = g["obs"]
            # Every array the export reads, checked against its CRC before anything of the episode is written.
            frames_of = {cam: obs[cam + "_image"][()] for cam in cameras}
            damage = damage_of(g, frames_of)
            if damage:
                message = f"damaged episode {name} in '{shard}': {damage}"
                if not a.skip_damaged:
                    shutil.rmtree(tmp, ignore_errors=True)
                    print(f"lerobot_export.py: {message}", file=sys.stderr)
                    sys.exit(DAMAGED_EXIT)
                print(f"skipped {message}", file=sys.stderr)
                continue
            episode_index += 1
            T = int(g.attrs["num_samples"])
            instruction, mode = text(g.attrs["instruction"]), text(g.attrs["failure_mode"])
            task_index = tasks.setdefault(instruction, len(tasks))
            state = np.concatenate([obs["robot0_joint_pos"][()], obs["robot0_gripper_qpos"][()],
                                    obs["robot0_eef_pos"][()], obs["robot0_eef_quat"][()]], axis=1).astype(np.float32)
            env_state = np.concatenate([obs["object_pos"][()], obs["object_quat"][()]], axis=1).astype(np.float32)
            done = np.zeros(T, bool)
            done[-1] = True
            columns = {
                "observation.state": state, "observation.environment_state": env_state,
                "action": g["actions"][()].astype(np.float32), "action.joint": g["actions_joint"][()].astype(np.float32),
                "timestamp": (np.arange(T) / fps).astype(np.float32), "frame_index": np.arange(T, dtype=np.int64),
                "episode_index": np.full(T, episode_index, np.int64), "index": np.arange(index, index + T, dtype=np.int64),
                "task_index": np.full(T, task_index, np.int64), "next.reward": g["rewards"][()].astype(np.float32),
                "next.done": done, "next.success": done & (mode == "success"),
                "progress": g["progress"][()].astype(np.float32), "phase": g["phase"][()].astype(np.int64),
            }
            arrays = {}
            for k, v in columns.items():
                if v.ndim == 2:
                    arrays[k] = pa.FixedSizeListArray.from_arrays(pa.array(v.reshape(-1)), v.shape[1])
                else:
                    arrays[k] = pa.array(v)
            arrays["failure_mode"] = pa.array([mode] * T, pa.string())
            arrays["source"] = pa.array([text(g.attrs["source"])] * T, pa.string())
            table = pa.table({k: arrays[k] for k in features if k in arrays})
            stats = {k: stats_of(columns[k]) for k in numeric}
            row = {"episode_index": episode_index, "tasks": [instruction], "length": T}
            c, fn = chunk_file(data_file)
            row.update({"data/chunk_index": c, "data/file_index": fn, "dataset_from_index": index, "dataset_to_index": index + T})
            for cam in cameras:
                frames = frames_of[cam]
                row.update(videos[cam].add_episode(frames))
                stats[f"observation.images.{cam}"] = image_stats(frames)
            for feature, s in stats.items():
                for stat, value in s.items():
                    row[f"stats/{feature}/{stat}"] = np.asarray(value).tolist()
            row.update({"meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0, "failure_mode": mode,
                        "success": mode == "success", "seed": int(g.attrs["seed"]), "source": text(g.attrs["source"]),
                        "object": text(g.attrs.get("object", "")), "container": text(g.attrs.get("container", "")),
                        "densereward_episode": source_index})
            episode_rows.append(row)
            all_stats.append(stats)
            progress_rows.append((columns["index"], columns["episode_index"], columns["frame_index"], columns["next.reward"]))
            data_rows.append(table)
            data_bytes += table.nbytes
            index += T
        if data_bytes > DATA_FILE_MB * 1024 * 1024:
            flush_data()
            data_file += 1
    if not episode_rows:
        shutil.rmtree(tmp, ignore_errors=True)
        sys.exit("error: every episode chosen is damaged; nothing was written")
    flush_data()
    for v in videos.values():
        v.close()

    meta = os.path.join(tmp, "meta")
    os.makedirs(os.path.join(meta, "episodes", "chunk-000"), exist_ok=True)
    pq.write_table(pa.Table.from_pylist(episode_rows), os.path.join(meta, "episodes", "chunk-000", "file-000.parquet"))
    task_table = pa.table({"task_index": pa.array(list(tasks.values()), pa.int64()),
                           "__index_level_0__": pa.array(list(tasks.keys()), pa.large_string())})
    task_table = task_table.replace_schema_metadata({b"pandas": json.dumps({
        "index_columns": ["__index_level_0__"], "column_indexes": [],
        "columns": [{"name": "task_index", "field_name": "task_index", "pandas_type": "int64", "numpy_type": "int64", "metadata": None},
                    {"name": None, "field_name": "__index_level_0__", "pandas_type": "unicode", "numpy_type": "object", "metadata": None}],
        "creator": {"library": "pyarrow", "version": pa.__version__}, "pandas_version": "2.0.0"}).encode()})
    pq.write_table(task_table, os.path.join(meta, "tasks.parquet"))
    dataset_stats = {k: jsonable(merge_stats([s[k] for s in all_stats])) for k in all_stats[0]}
    with open(os.path.join(meta, "stats.json"), "w") as f:
        json.dump(dataset_stats, f, indent=4)
    # The dataset does not name its robot (the URDF is in the run's config.yaml): null, as LeRobot
    # writes for a dataset created without one.
    info = {"codebase_version": "v3.0", "robot_type": None,
            "total_episodes": len(episode_rows), "total_frames": index, "total_tasks": len(tasks),
            "chunks_size": CHUNK_SIZE, "data_files_size_in_mb": DATA_FILE_MB, "video_files_size_in_mb": VIDEO_FILE_MB,
            "fps": fps, "splits": {"train": f"0:{len(episode_rows)}"},
            "data_path": "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet",
            "video_path": "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4",
            "features": features}
    with open(os.path.join(meta, "info.json"), "w") as f:
        json.dump(info, f, indent=4)
    progress = pa.table({"index": np.concatenate([p[0] for p in progress_rows]),
                         "episode_index": np.concatenate([p[1] for p in progress_rows]),
                         "frame_index": np.concatenate([p[2] for p in progress_rows]),
                         "progress_sparse": np.concatenate([p[3] for p in progress_rows]),
                         "progress_dense": np.concatenate([p[3] for p in progress_rows])})
    progress = progress.replace_schema_metadata({b"reward_model_path": b"densereward dense label r_t (both columns)"})
    pq.write_table(progress, os.path.join(tmp, "sarm_progress.parquet"))
    os.replace(tmp, a.out)
    seconds = time.time() - started
    print(f"wrote {len(episode_rows)} episodes, {index} frames, {len(cameras)} cameras to {a.out} as LeRobot v3.0 "
          f"in {seconds:.1f} s ({index / max(seconds, 1e-9):.0f} frames/s)")


main()
