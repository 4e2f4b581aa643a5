#!/usr/bin/env python3
"""experiments/common/protocol.py and the steer experiment's selection rule: declared scene sets that
share a run seed, or runs that played a scene of another set, are refused; the test-once guard lets a
recipe digest through once, refuses a second look, and records a forced one with its reason; the
digest follows the recipe's files and settings; steer_summary.py --select picks the variant with the
lowest mean d_min over every trainer seed and validation mpc.seed, and refuses a missing run.

Usage: protocol_test.py REPO WORKDIR"""
import json
import shutil
import subprocess
import sys
from pathlib import Path

repo, work = Path(sys.argv[1]), Path(sys.argv[2])
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
script = repo / "experiments" / "common" / "protocol.py"


def run(*args, ok=True):
    r = subprocess.run([sys.executable, str(script), *map(str, args)], capture_output=True, text=True)
    assert (r.returncode == 0) == ok, (args, r.returncode, r.stdout, r.stderr)
    return r.stdout + r.stderr


def protocol(name, **sets):
    p = {"selection_rule": "the lowest mean d_min over the validation scenes",
         "training": {"data_seeds": [1], "mpc_seeds": [101, 102]},
         "validation": {"data_seeds": [2], "mpc_seeds": [1, 107], "mpc_episodes": 10},
         "test": {"data_seeds": [3], "mpc_seeds": [2026], "mpc_episodes": 50}}
    for role, value in sets.items():
        p[role] = value
    path = work / name
    path.write_text(json.dumps(p))
    return path


# The project's own protocol is valid, and its sets disjoint.
assert "disjoint" in run("check", repo / "experiments" / "steer" / "protocol.json")
good = protocol("good.json")
assert "disjoint" in run("check", good)
assert run("get", good, "test.mpc_seeds").strip() == "2026"
assert run("get", good, "validation.mpc_seeds").split() == ["1", "107"]
assert "has no entry 2" in run("get", good, "training.mpc_seeds", 2, ok=False)
# Sets that share a run seed share scenes: refused naming the sets and the key.
shared = protocol("shared.json", test={"data_seeds": [3], "mpc_seeds": [107]})
assert "the validation and test sets share mpc_seeds [107]" in run("check", shared, ok=False)
shared = protocol("shared_data.json", training={"data_seeds": [2], "mpc_seeds": [101]})
assert "the training and validation sets share data_seeds [2]" in run("check", shared, ok=False)
no_rule = json.loads(good.read_text())
del no_rule["selection_rule"]
(work / "no_rule.json").write_text(json.dumps(no_rule))
assert "no 'selection_rule'" in run("check", work / "no_rule.json", ok=False)
(work / "bad_seed.json").write_text(json.dumps({**no_rule, "selection_rule": "x", "test": {"mpc_seeds": ["a"]}}))
assert "test.mpc_seeds is not a list of integer seeds" in run("check", work / "bad_seed.json", ok=False)

# Runs: the scenes they played, against the declared sets and one another.
def mpc_json(name, seed, scenes):
    path = work / name
    path.write_text(json.dumps({"seed": seed, "episodes": len(scenes), "scene_seeds": scenes}))
    return path


val = mpc_json("val.json", 1, [11, 12, 13])
tst = mpc_json("test.json", 2026, [21, 22])
assert "disjoint" in run("check", good, "--runs", f"validation={val}", f"test={tst}")
clash = mpc_json("clash.json", 2026, [21, 12])
out = run("check", good, "--runs", f"validation={val}", f"test={clash}", ok=False)
assert "1 scene(s) played in both the validation set" in out and "scene seed 12" in out, out
undeclared = mpc_json("undeclared.json", 5, [31])
assert "mpc.seed 5 is not one of the test set's declared mpc_seeds [2026]" in \
    run("check", good, "--runs", f"test={undeclared}", ok=False)

# The digest: the same recipe the same digest; another setting or file content another.
cfg = work / "config.yaml"
cfg.write_text("a: 1\n")
d1 = run("digest", good, "--file", cfg, "--setting", "variant=v2dagger4", "SEEDS=1 2").strip()
d2 = run("digest", good, "--file", cfg, "--setting", "SEEDS=1 2", "variant=v2dagger4").strip()
assert d1 == d2 and len(d1) == 16, (d1, d2)
assert run("digest", good, "--file", cfg, "--setting", "variant=v2rank", "SEEDS=1 2").strip() != d1
cfg.write_text("a: 2\n")
assert run("digest", good, "--file", cfg, "--setting", "variant=v2dagger4", "SEEDS=1 2").strip() != d1

# The guard: once, then refused, then forced with a reason, which the ledger keeps.
ledger = work / "ledger" / "test_ledger.jsonl"
assert "test-set evaluation number 1" in run("guard", ledger, d1, "--recipe", "variant=v2dagger4")
out = run("guard", ledger, d1, ok=False)
assert f"recipe {d1} was evaluated on the test set 1 time(s) already" in out and "refused" in out, out
assert "needs a reason" in run("guard", ledger, d1, "--force", " ", ok=False)
lines = ledger.read_text().splitlines()
assert len(lines) == 1, lines  # a refused look leaves no entry
assert "forced: rerun after a crash" in run("guard", ledger, d1, "--force", "rerun after a crash")
assert "test-set evaluation number 1" in run("guard", ledger, "0123456789abcdef")  # another recipe
entries = [json.loads(x) for x in ledger.read_text().splitlines()]
assert [e["digest"] for e in entries] == [d1, d1, "0123456789abcdef"], entries
assert entries[1]["forced"] == "rerun after a crash" and entries[1]["time"] == 2 and "forced" not in entries[0]
assert entries[0]["recipe"] == "variant=v2dagger4"
# A damaged ledger is not overwritten.
with ledger.open("a") as f:
    f.write("{not json\n")
before = ledger.read_text()
assert "test_ledger.jsonl:4: not a JSON line" in run("guard", ledger, "fedcba9876543210", ok=False)
assert ledger.read_text() == before

# The selection rule of experiments/steer: the lowest mean over trainer seeds and validation seeds.
out_dir = work / "steer"
avg = {("v2rank", 1, 1): 0.20, ("v2rank", 2, 1): 0.10, ("v2rank", 1, 107): 0.20, ("v2rank", 2, 107): 0.18,
       ("v2dagger", 1, 1): 0.15, ("v2dagger", 2, 1): 0.16, ("v2dagger", 1, 107): 0.15, ("v2dagger", 2, 107): 0.15}
for (variant, seed, mpc_seed), v in avg.items():
    for name, rows in ((f"{variant}_seed{seed}", {"learned": {"avg": v}}), ("baselines", {"random": {"avg": 0.45}})):
        d = out_dir / "mpc" / f"seed{mpc_seed}" / name
        d.mkdir(parents=True, exist_ok=True)
        (d / "mpc.json").write_text(json.dumps({"seed": mpc_seed, "rows": rows}))
summary = repo / "experiments" / "steer" / "steer_summary.py"
models = ["v2rank_seed1", "v2rank_seed2", "v2dagger_seed1", "v2dagger_seed2"]
r = subprocess.run([sys.executable, str(summary), str(out_dir), *models, "--select"], capture_output=True, text=True)
assert r.returncode == 0 and r.stdout.strip() == "v2dagger", (r.stdout, r.stderr)  # 0.1525 against 0.17
(out_dir / "mpc" / "seed107" / "v2dagger_seed2" / "mpc.json").unlink()
r = subprocess.run([sys.executable, str(summary), str(out_dir), *models, "--select"], capture_output=True, text=True)
assert r.returncode != 0 and "seed107/v2dagger_seed2/mpc.json is missing" in r.stderr, r.stderr
print("protocol: ok")
