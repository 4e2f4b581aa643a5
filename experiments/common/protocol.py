#!/usr/bin/env python3
"""An experiment's declared scene sets and its test-once guard (experiments/common/README.md).

A protocol file (JSON) declares the scene sets an experiment may use and the rule that picks its
final recipe, before any result is seen:

    {"selection_rule": "the variant with the lowest mean d_min over the validation scenes ...",
     "validation": {"mpc_seeds": [1, 107, 108], "mpc_episodes": 10, "data_seeds": [2]},
     "test":       {"mpc_seeds": [20261225], "mpc_episodes": 50, "data_seeds": [3]},
     "training":   {"mpc_seeds": [101, 102, 103, 104, 105, 106], "data_seeds": [1]}}

Every scene is a function of its set's run seed and its index (hashed: `mpc.seed`, `generate
--seed`), so sets with no run seed in common share no scene; `check` refuses a protocol whose sets
share one, and compares the scenes that runs actually played (mpc.json's `scene_seeds`) where
they are given.

The test set is touched once per recipe: `guard LEDGER DIGEST` refuses a recipe digest that the
ledger (a JSON-lines file kept with the experiment, committed) already holds, unless `--force
REASON` is given, and records every evaluation it lets through, forced ones with their reason,
so the ledger shows how often the test set was seen. `digest` is the recipe's: the protocol, the
files that define it and its settings, never the results.

Usage: protocol.py check PROTOCOL [--runs ROLE=MPC_JSON ...]
       protocol.py get PROTOCOL ROLE.KEY [INDEX]   (a value, a list's values one per word, or its INDEX-th)
       protocol.py digest PROTOCOL [--file F ...] [--setting K=V ...]
       protocol.py guard LEDGER DIGEST [--recipe TEXT] [--force REASON]
Standard library only."""
import argparse
import datetime
import hashlib
import json
import sys
from pathlib import Path

ROLES = ("training", "validation", "test")
SEED_KEYS = ("mpc_seeds", "data_seeds")


def fail(message):
    sys.exit(f"protocol: {message}")


def load_protocol(path):
    try:
        protocol = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")
    if not isinstance(protocol, dict):
        fail(f"{path}: not a JSON object")
    for role in ("validation", "test"):
        if role not in protocol:
            fail(f"{path}: no '{role}' scene set (a protocol declares validation and test sets)")
    if not str(protocol.get("selection_rule", "")).strip():
        fail(f"{path}: no 'selection_rule' (the rule that picks the final recipe on the validation set)")
    for role in ROLES:
        sets = protocol.get(role)
        if sets is None:
            continue
        if not isinstance(sets, dict):
            fail(f"{path}: '{role}' is not an object")
        for key in SEED_KEYS:
            seeds = sets.get(key, [])
            if not isinstance(seeds, list) or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds):
                fail(f"{path}: {role}.{key} is not a list of integer seeds")
    return protocol


def check(protocol_path, runs):
    protocol = load_protocol(protocol_path)
    for key in SEED_KEYS:
        for i, a in enumerate(ROLES):
            for b in ROLES[i + 1:]:
                shared = sorted(set(protocol.get(a, {}).get(key, [])) & set(protocol.get(b, {}).get(key, [])))
                if shared:
                    fail(f"{protocol_path}: the {a} and {b} sets share {key} {shared}: they would share scenes")
    # The scenes runs played, where given: ROLE=mpc.json.
    played = {}
    for spec in runs:
        role, _, path = spec.partition("=")
        if role not in ROLES or not path:
            fail(f"--runs {spec}: ROLE=MPC_JSON with ROLE one of {', '.join(ROLES)}")
        try:
            run = json.loads(Path(path).read_text())
        except (OSError, ValueError) as e:
            fail(f"{path}: {e}")
        seed = run.get("seed")
        declared = protocol[role].get("mpc_seeds", []) if role in protocol else []
        if seed not in declared:
            fail(f"{path}: mpc.seed {seed} is not one of the {role} set's declared mpc_seeds {declared}")
        played.setdefault(role, {}).update({s: path for s in run.get("scene_seeds", [])})
    for i, a in enumerate(ROLES):
        for b in ROLES[i + 1:]:
            both = set(played.get(a, {})) & set(played.get(b, {}))
            if both:
                s = sorted(both)[0]
                fail(f"{len(both)} scene(s) played in both the {a} set ({played[a][s]}) and the {b} set "
                     f"({played[b][s]}), e.g. scene seed {s}")
    print(f"protocol: {protocol_path}: the scene sets are disjoint")


def get(protocol_path, what, index):
    protocol = load_protocol(protocol_path)
    role, _, key = what.partition(".")
    if role not in protocol or key not in protocol[role]:
        fail(f"{protocol_path}: no {what}")
    value = protocol[role][key]
    if index is not None:
        if not isinstance(value, list) or not 0 <= index < len(value):
            fail(f"{protocol_path}: {what} has no entry {index} (it declares {value})")
        value = value[index]
    print(" ".join(map(str, value)) if isinstance(value, list) else value)


def digest(protocol_path, files, settings):
    h = hashlib.sha256()
    h.update(json.dumps(load_protocol(protocol_path), sort_keys=True).encode())
    for f in files:
        try:
            h.update(f"\0file {Path(f).name}\0".encode() + Path(f).read_bytes())
        except OSError as e:
            fail(f"{f}: {e}")
    for s in sorted(settings):
        if "=" not in s:
            fail(f"--setting {s}: KEY=VALUE")
        h.update(f"\0setting {s}".encode())
    print(h.hexdigest()[:16])


def guard(ledger_path, recipe_digest, recipe, force):
    ledger = Path(ledger_path)
    entries = []
    if ledger.exists():
        for n, line in enumerate(ledger.read_text().splitlines(), 1):
            if not line.strip():
                continue
            try:
                entries.append(json.loads(line))
            except ValueError as e:
                fail(f"{ledger}:{n}: not a JSON line ({e}); the ledger is not rewritten")
    before = [e for e in entries if e.get("digest") == recipe_digest]
    if before and force is None:
        fail(f"recipe {recipe_digest} was evaluated on the test set {len(before)} time(s) already "
             f"(first {before[0].get('date')}, {ledger}); a second look is refused: pass --force REASON "
             f"(FORCE=REASON in the experiment script), which the ledger records")
    if force is not None and not force.strip():
        fail("--force needs a reason, which the ledger records")
    entry = {"digest": recipe_digest, "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
             "recipe": recipe, "time": len(before) + 1}
    if force is not None:
        entry["forced"] = force
    ledger.parent.mkdir(parents=True, exist_ok=True)
    with ledger.open("a") as f:
        f.write(json.dumps(entry) + "\n")
    print(f"protocol: recipe {recipe_digest}: test-set evaluation number {entry['time']} recorded in {ledger}"
          + (f" (forced: {force})" if force is not None else ""))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check")
    c.add_argument("protocol")
    c.add_argument("--runs", nargs="*", default=[])
    q = sub.add_parser("get")
    q.add_argument("protocol")
    q.add_argument("what")
    q.add_argument("index", nargs="?", type=int)
    d = sub.add_parser("digest")
    d.add_argument("protocol")
    d.add_argument("--file", nargs="*", default=[])
    d.add_argument("--setting", nargs="*", default=[])
    g = sub.add_parser("guard")
    g.add_argument("ledger")
    g.add_argument("digest")
    g.add_argument("--recipe", default="")
    g.add_argument("--force", default=None)
    a = p.parse_args()
    if a.command == "check":
        check(a.protocol, a.runs)
    elif a.command == "get":
        get(a.protocol, a.what, a.index)
    elif a.command == "digest":
        digest(a.protocol, a.file, a.setting)
    else:
        guard(a.ledger, a.digest, a.recipe, a.force)


if __name__ == "__main__":
    main()
