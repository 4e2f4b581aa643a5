#!/usr/bin/python3
"""Damaged data never passes silently: a generated dataset of 3 episodes in 2 shards, damaged with
h5py as a careless user or a failing disk would, then read by eval, shape, export swift, export
lerobot, report and the Python package:

- a reward of 7.5 written into demo_0 (its checksum no longer matches) and a NaN progress in demo_1
  (its part checksums removed, as in a dataset written before they were stored: the range check
  finds it): every reader refuses, naming the episode; --skip-damaged lists both, counts neither;
- a changed camera frame in demo_2: refused by the readers that read frames, never by a scorer
  that reads none;
- a truncated shard: refused naming it, or skipped with its episodes;
- export swift leaves nothing behind when it fails; export lerobot (the test environment's Python)
  refuses naming the episode, no traceback, or skips it; the oracle refuses a label outside [0, 1].

Usage: damaged_data_test.py DENSEREWARD CONFIG WORK_DIR PYTHON_PACKAGE_DIR (- where the bindings are not built)
"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

cli, config, work, package = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(*args, ok=True, text=None, absent=None):
    r = subprocess.run([cli, *args], capture_output=True, text=True, timeout=600)
    out = r.stdout + r.stderr
    if ok != (r.returncode == 0):
        fail(f"{' '.join(args)}: exit {r.returncode}, expected {'0' if ok else 'non-zero'}:\n{out}")
    if text is not None and text not in out:
        fail(f"{' '.join(args)}: {text!r} not in:\n{out}")
    if absent is not None and absent in out:
        fail(f"{' '.join(args)}: {absent!r} in:\n{out}")
    return out


clean = os.path.join(work, "clean")
run("generate", config, "--episodes", "3", "--episodes-per-shard", "2", "--out", clean, "--seed", "5")

# Labels: a reward of 7.5 (checksum mismatch) and a NaN progress (no part checksums: the range check).
labels = os.path.join(work, "labels")
shutil.copytree(clean, labels)
with h5py.File(os.path.join(labels, "data_000.hdf5"), "r+") as f:
    f["data/demo_0/rewards"][5] = 7.5
    f["data/demo_1/progress"][3] = np.nan
    del f["data/demo_1"].attrs["part_checksums"]
run("eval", labels, "--scorer", "oracle", "--out", os.path.join(work, "e0"), ok=False,
    text="damaged episode demo_0 in '")
out = run("eval", labels, "--scorer", "oracle", "--out", os.path.join(work, "e1"), "--skip-damaged",
          text="skipped 2 damaged episodes:")
if "'rewards' does not match its checksum" not in out or "progress[3] is nan, not a number in [0, 1]" not in out:
    fail("the damage is not named:\n" + out)
report = json.load(open(os.path.join(work, "e1", "eval.json")))
if [e["episode"] for e in report["episodes"]] != [2] or len(report["skipped_damaged"]) != 2:
    fail(f"eval --skip-damaged counted {[e['episode'] for e in report['episodes']]}, skipped {report['skipped_damaged']}")
if report["mae"]["all"]["all"] != 0.0:
    fail(f"the oracle's MAE over the good episode is {report['mae']['all']['all']}")
run("shape", labels, "--scorer", "oracle", "--out", os.path.join(work, "shaped.csv"), ok=False, text="damaged episode")
if os.path.exists(os.path.join(work, "shaped.csv")):
    fail("a refused shape wrote its CSV")
run("shape", labels, "--scorer", "oracle", "--out", os.path.join(work, "shaped.csv"), "--skip-damaged")
rows = open(os.path.join(work, "shaped.csv")).read().splitlines()[1:]
if not rows or {r.split(",")[0] for r in rows} != {"2"}:
    fail("shape --skip-damaged wrote rows of damaged episodes")
run("report", labels, "--out", os.path.join(work, "report0"), ok=False, text="damaged episode")
run("report", labels, "--out", os.path.join(work, "report1"), "--skip-damaged", text="skipped 2 damaged episodes")

# A changed camera frame: the frames' checksum; a scorer that reads no images is not stopped.
frames = os.path.join(work, "frames")
shutil.copytree(clean, frames)
with h5py.File(os.path.join(frames, "data_001.hdf5"), "r+") as f:
    image = f["data/demo_2/obs/exterior_image"]
    frame = image[4]
    frame[10, 10] = 255 - frame[10, 10]
    image[4] = frame
run("eval", frames, "--scorer", "time_linear", "--out", os.path.join(work, "e2"))
swift = os.path.join(work, "swift", "train.jsonl")
os.makedirs(os.path.dirname(swift))
run("export", "swift", frames, "--out", swift, ok=False, text="its exterior frames do not match their checksum")
left = sorted(os.listdir(os.path.dirname(swift)))
if left:
    fail(f"a failed export swift left {left}")
run("export", "swift", frames, "--out", swift, "--skip-damaged", text="skipped 1 damaged episode")
lines = open(swift).read().splitlines()
if not lines or any("demo_2" in line for line in lines):
    fail("export swift --skip-damaged exported the damaged episode")
# LeRobot (the test environment's Python, with pyarrow and PyAV): the exporter checks every array it
# reads before it writes anything of the episode; the refusal names it, without a traceback.
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
python = subprocess.run(["bash", os.path.join(root, "scripts", "python_env.sh")], capture_output=True, text=True,
                        check=True).stdout.strip()
lerobot = os.path.join(work, "lerobot")
r = subprocess.run([cli, "export", "lerobot", frames, "--out", lerobot, "--python", python], capture_output=True,
                   text=True, timeout=600)
if r.returncode == 0 or "Traceback" in r.stderr or "damaged episode demo_2" not in r.stderr \
        or "'obs/exterior_image' does not match its checksum" not in r.stderr:
    fail(f"export lerobot on a damaged dataset: exit {r.returncode}\n{r.stderr}")
if os.path.exists(lerobot) or os.path.exists(lerobot + ".partial"):
    fail("a refused export lerobot left files")
r = subprocess.run([cli, "export", "lerobot", frames, "--out", lerobot, "--python", python, "--skip-damaged"],
                   capture_output=True, text=True, timeout=600)
info = json.load(open(os.path.join(lerobot, "meta", "info.json"))) if r.returncode == 0 else {}
if r.returncode != 0 or "skipped damaged episode demo_2" not in r.stderr or info.get("total_episodes") != 2:
    fail(f"export lerobot --skip-damaged: exit {r.returncode}, {info.get('total_episodes')} episodes\n{r.stderr}")

# A truncated shard.
cut = os.path.join(work, "truncated")
shutil.copytree(clean, cut)
os.truncate(os.path.join(cut, "data_001.hdf5"), 100000)
run("eval", cut, "--scorer", "oracle", "--out", os.path.join(work, "e3"), ok=False, text="data_001.hdf5")
run("eval", cut, "--scorer", "oracle", "--out", os.path.join(work, "e4"), "--skip-damaged",
    text="skipped 1 damaged episode:\n  shard '")
if [e["episode"] for e in json.load(open(os.path.join(work, "e4", "eval.json")))["episodes"]] != [0, 1]:
    fail("eval --skip-damaged over a truncated shard")

# The Python package (where the bindings are built).
if package == "-":
    print("damaged data: refused by name, skipped and listed with --skip-damaged, nothing left behind "
          "(the Python package not built here): ok")
    sys.exit(0)
sys.path.insert(0, package)
import densereward  # noqa: E402

try:
    densereward.Dataset(labels)
    fail("Dataset read a damaged dataset")
except densereward.RunError as e:
    if "damaged episode demo_0" not in str(e):
        fail(str(e))
data = densereward.Dataset(labels, skip_damaged=True)
if len(data) != 1 or len(data.damaged) != 2:
    fail(f"Dataset(skip_damaged=True): {len(data)} episodes, damaged {data.damaged}")
oracle = densereward.Scorer("oracle")
image = np.zeros((8, 8, 3), np.uint8)
for bad in (7.5, float("nan")):
    try:
        oracle.score("x", image, privileged={"reward_label": bad})
        fail(f"the oracle passed on a label of {bad}")
    except densereward.RunError as e:
        if "not a number in [0, 1]" not in str(e):
            fail(str(e))
print("damaged data: refused by name, skipped and listed with --skip-damaged, nothing left behind: ok")
