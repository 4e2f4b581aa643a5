#!/usr/bin/env python3
"""experiments/steer/mpc_scenes.py over a real `densereward mpc` run: its scene table equals the scenes'
averages that `mpc` wrote itself (mpc.json `scenes`), and runs of other scenes are refused.

Usage: mpc_scenes_test.py DENSEREWARD CONFIG SCRIPT WORKDIR"""
import json
import shutil
import subprocess
import sys
from pathlib import Path

cli, config, script, work = sys.argv[1], sys.argv[2], sys.argv[3], Path(sys.argv[4])
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
out = work / "run"
subprocess.run([cli, "mpc", config, "--scorer", "ideal", "--scorer", "random", "--no-videos", "--out", str(out),
                "--set", "mpc.episodes=3", "--set", "mpc.steps=1", "--set", "mpc.tasks=[can, cup]"],
               check=True, stdout=subprocess.DEVNULL)
run = json.loads((out / "mpc.json").read_text())
table = subprocess.run([sys.executable, script, f"{out}/mpc.json:ideal", f"{out}/mpc.json:random",
                        "--label", "ideal", "random", "--fail", "0.2"],
                       check=True, capture_output=True, text=True).stdout
rows = [line for line in table.splitlines() if line.startswith("| ") and line[2].isdigit()]
assert len(rows) == 3, table
for k, line in enumerate(rows):
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[0] == str(k), line
    for name, cell in zip(["ideal", "random"], cells[1:]):
        assert cell == f"{run['rows'][name]['scenes'][k]:.3f}", (name, k, cell, run["rows"][name]["scenes"])
random = run["rows"]["random"]["scenes"]
assert f"| scenes above 0.2 m | {sum(x > 0.2 for x in run['rows']['ideal']['scenes'])} | " \
       f"{sum(x > 0.2 for x in random)} |" in table, table
assert "- ideal / random: " in table, table

# A run of other scenes (another mpc.seed) is refused, naming both files.
other = json.loads((out / "mpc.json").read_text())
other["seed"] = run["seed"] + 1
(work / "other.json").write_text(json.dumps(other))
r = subprocess.run([sys.executable, script, f"{out}/mpc.json:ideal", f"{work}/other.json:ideal"],
                   capture_output=True, text=True)
assert r.returncode != 0 and "not the same scenes" in r.stderr and "other.json" in r.stderr, r.stderr
r = subprocess.run([sys.executable, script, f"{out}/mpc.json:learned"], capture_output=True, text=True)
assert r.returncode != 0 and "no row 'learned' (rows: ideal, random)" in r.stderr, r.stderr
print("mpc_scenes: ok")
