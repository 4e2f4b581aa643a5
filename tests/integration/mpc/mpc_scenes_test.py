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
# The intra-class correlation of a scene's tasks, computed here from the one-way ANOVA's mean squares.
def icc(groups):
    n, k = len(groups), len(groups[0])
    means = [sum(g) / k for g in groups]
    grand = sum(means) / n
    msb = k * sum((m - grand) ** 2 for m in means) / (n - 1)
    msw = sum((x - m) ** 2 for g, m in zip(groups, means) for x in g) / (n * (k - 1))
    return (msb - msw) / (msb + (k - 1) * msw)


row = run["rows"]["random"]
expected = icc([list(v) for v in zip(row["can"]["d_min"], row["cup"]["d_min"])])
line = next(x for x in table.splitlines() if x.startswith("| ICC of a scene's tasks | "))
assert line.split(" | ")[2].strip(" |") == ("n/a" if expected != expected else f"{expected:.3f}"), (line, expected)
# Hand-computed: scenes {1, 3} and {5, 7}: MSB = 2 * (4 + 4) / 1 = 16, MSW = 4 / 2 = 2, ICC = 14 / 18.
sys.path.insert(0, str(Path(script).parent))
import mpc_scenes  # noqa: E402
assert abs(mpc_scenes.intraclass_correlation([[1, 3], [5, 7]]) - 14 / 18) < 1e-12
assert mpc_scenes.intraclass_correlation([[1, 1], [1, 1]]) != mpc_scenes.intraclass_correlation([[1, 1], [1, 1]])  # NaN

# The paired difference random - ideal over the same scenes: its mean is the difference of the means.
ideal = run["rows"]["ideal"]["scenes"]
diff = sum(r - i for r, i in zip(random, ideal)) / len(ideal)
line = next(x for x in table.splitlines() if x.startswith("- random - ideal: "))
assert line.startswith(f"- random - ideal: {diff:.3f} ± "), (line, diff)
low, high = [float(v) for v in line.split("95% [")[1].rstrip("]").split(", ")]
assert low <= diff + 1e-3 and diff - 1e-3 <= high, line
assert min(r - i for r, i in zip(random, ideal)) - 1e-3 <= low and high <= max(r - i for r, i in zip(random, ideal)) + 1e-3, line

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
