#!/usr/bin/env python3
"""The reward-model input contract in Python, checked against the product.

Builds the inputs of plugins/common/reward_inputs/reward_inputs.h from a dataset's frames with
NumPy and OpenCV (frames resized to S x S by pixel-area averaging, RGB planes v / 255 - 0.5,
history frames every `stride` labelled frames, oldest first; the instruction's lower-case words
hashed with FNV-1a into D bins, scaled to unit length), runs an ONNX model written by
`densereward export onnx` with onnxruntime, and compares its rewards with the predictions an
`eval` of the same model wrote (eval.json keeps 4 decimals, so agreement is within 5e-5).

It shows that a model trained in PyTorch on inputs built this way runs in the `onnx` scorer.

  pip install onnxruntime opencv-python-headless h5py numpy
  densereward export onnx MODEL.pt --out model.onnx
  densereward eval DATASET --scorer learned --set scorer.model=MODEL.pt --out EVAL
  tools/onnx_side_by_side.py model.onnx EVAL/eval.json DATASET [--camera exterior] [--episodes 6]
"""
import argparse
import glob
import json
import sys

import cv2
import h5py
import numpy as np
import onnx
import onnxruntime as ort


def words(text):
    out, cur = [], ""
    for ch in text:
        if ch.isalnum():
            cur += ch.lower()
        elif cur:
            out.append(cur)
            cur = ""
    if cur:
        out.append(cur)
    return out


def fnv1a(word):
    h = 2166136261
    for c in word.encode():
        h = ((h ^ c) * 16777619) & 0xFFFFFFFF
    return h


def instruction_features(text, dim):
    v = np.zeros(dim, np.float32)
    for w in words(text):
        v[fnv1a(w) % dim] += 1
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def history_frames(times, current, history, stride):
    """densereward/history.h: the frames recorded closest to t - k stride, the later on a tie."""
    out = []
    for k in range(history, 0, -1):
        want = times[current] - k * stride
        best = 0
        for i in range(current + 1):
            if abs(times[i] - want) <= abs(times[best] - want) + 1e-6:
                best = i
        out.append(best)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model")
    ap.add_argument("eval_json")
    ap.add_argument("dataset")
    ap.add_argument("--camera", default="exterior")
    ap.add_argument("--episodes", type=int, default=6)
    a = ap.parse_args()

    meta = {p.key: p.value for p in onnx.load(a.model).metadata_props}
    H = int(meta["densereward.history"])
    # Strides are seconds; models of the first release gave frames at 20 Hz.
    stride = (float(meta["densereward.history_stride_s"]) if "densereward.history_stride_s" in meta
              else int(meta["densereward.stride"]) * 0.05)
    cameras = [c for c in meta.get("densereward.cameras", "").split(",") if c] or [a.camera]
    S, D = int(meta["densereward.size"]), int(meta["densereward.text_dim"])
    session = ort.InferenceSession(a.model)
    evaluation = json.load(open(a.eval_json))
    groups = {}
    for shard in sorted(glob.glob(a.dataset + "/*.hdf5")):
        f = h5py.File(shard, "r")
        for name in f["data"]:
            groups[int(name.split("_")[1])] = f["data"][name]

    worst, frames_done = 0.0, 0
    for e in evaluation["episodes"][: a.episodes]:
        g = groups[e["episode"]]
        views = [[np.transpose(cv2.resize(im, (S, S), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0 - 0.5,
                               (2, 0, 1)) for im in g["obs/%s_image" % c][:]] for c in cameras]
        frames = views[0]
        dt = float(g.attrs.get("frame_dt", 0.05))
        times = [i * dt for i in range(len(frames))]
        stack = np.stack([np.concatenate([planes[i] for planes in views
                                          for i in history_frames(times, t, H, stride) + [t]])
                          for t in range(len(frames))])
        instruction = g.attrs["instruction"]
        instruction = instruction.decode() if isinstance(instruction, bytes) else str(instruction)
        text = np.tile(instruction_features(instruction, D), (len(frames), 1))
        rewards = session.run(None, {"frames": stack, "instruction": text})[0][:, 0]
        predicted = np.array([np.nan if p is None else p for p in e["predicted"]], np.float64)
        worst = max(worst, float(np.nanmax(np.abs(rewards - predicted))))
        frames_done += len(frames)
    print("%d frames of %d episodes: max |onnxruntime - eval.json| = %.2g" % (frames_done, min(a.episodes, len(evaluation["episodes"])), worst))
    return 0 if worst <= 1e-4 else 1


if __name__ == "__main__":
    sys.exit(main())
