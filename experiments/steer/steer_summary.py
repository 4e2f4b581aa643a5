#!/usr/bin/env python3
"""The tables of experiments/steer/steer_experiment.sh, from the JSON files the product wrote.

steer_summary.py OUT MODEL...            the validation tables: MPC's d_min on every validation
                                         mpc.seed (OUT/mpc/seedS/), mean +- sd over trainer seeds,
                                         the task outcomes, the evaluation on the validation set
steer_summary.py OUT MODEL... --select   the variant the protocol's selection rule picks: the lowest
                                         mean d_min over every trainer seed and validation mpc.seed
                                         (ties: the first listed); refused when a run is missing
steer_summary.py OUT MODEL... --test DIR the test tables of the models (one variant) in DIR
                                         (DIR/mpc/, DIR/eval/): d_min with se over scenes, the paired
                                         differences from random and constant with 95% intervals,
                                         the outcomes, MAE and VOC with bootstrap intervals

Every ± says whether it is sd or se."""
import argparse
import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "common"))
from stats import bootstrap_interval, mean_sd  # noqa: E402


def knn_reference(evaluation):
    """The kNN reference of an eval.json (`label_floor` in runs written before it was renamed)."""
    return evaluation.get("knn_reference") or evaluation.get("label_floor") or {}


def variant_of(model):
    return model.split("_seed")[0]


def load(path):
    return json.loads(Path(path).read_text())


def tasks_of(run):
    return [t for t, v in next(iter(run["rows"].values())).items() if isinstance(v, dict) and "mean" in v]


def seed_dirs(out):
    return sorted((d for d in (out / "mpc").glob("seed*") if (d / "baselines" / "mpc.json").exists()),
                  key=lambda d: int(d.name[4:]))


def outcome_cells(row):
    o = row.get("outcomes") or {}
    n = o.get("episodes") or 0
    return [f"{o.get(k, 0)}/{n}" if n else "n/a" for k in ("contact", "grasp", "lift", "placed", "d_min_below_3cm")]


def mpc_tables(out, models, d):
    base = load(d / "baselines" / "mpc.json")
    tasks = tasks_of(base)
    print(f"\n### mpc.seed {base['seed']}: {base['episodes']} episodes (scenes) per task, {base['steps']} steps\n")
    print("Mean d_min (m); a row without a model: one run, ± se over the scenes; learned: mean ± sd over "
          "the trainer seeds of the per-seed means. Lower is better.\n")
    print("| row | " + " | ".join(tasks) + " | Avg |")
    print("|---" * (len(tasks) + 2) + "|")
    for name, row in base["rows"].items():
        se = row.get("avg_se_scenes")
        print(f"| {name} | " + " | ".join(mean_sd([row[t]["mean"]]) for t in tasks) + f" | {mean_sd([row['avg']])}"
              + (f" ± {se:.3f} (se)" if se is not None else "") + " |")
    for variant in dict.fromkeys(variant_of(m) for m in models):
        runs = [load(d / m / "mpc.json")["rows"]["learned"] for m in models
                if variant_of(m) == variant and (d / m / "mpc.json").exists()]
        if runs:
            print(f"| learned {variant} ({len(runs)} seed{'s' if len(runs) != 1 else ''}) | "
                  + " | ".join(mean_sd([r[t]["mean"] for r in runs]) for t in tasks)
                  + f" | {mean_sd([r['avg'] for r in runs])} (sd) |")


def validation(out, models):
    print("# Does the learned reward model steer? Validation (experiments/steer/steer_experiment.sh)\n")
    print("Every choice of the recipe is made on these scenes (experiments/steer/protocol.json); the test "
          "set is in OUT/test/test.md, run once per recipe.")
    for d in seed_dirs(out):
        mpc_tables(out, models, d)
    print("\nEvaluation on the validation set (its own run seed: no scene shared with training), MAE (lower "
          "is better) with the kNN reference of the same history beside it (a reference, not a bound), VOC on "
          "success episodes (higher is better); learned rows: mean ± sd over trainer seeds.\n")
    evaluation_table(out / "eval", models, ("time_linear", "constant"))
    print(f"\nThe selection rule picks: {select(out, models, quiet=True) or 'n/a (a validation run is missing)'}")


def evaluation_table(root, models, baselines):
    modes, rows = None, []
    for variant in dict.fromkeys(variant_of(m) for m in models):
        evals = [load(root / m / "eval.json") for m in models
                 if variant_of(m) == variant and (root / m / "eval.json").exists()]
        if not evals:
            continue
        modes = modes or sorted(k for k in evals[0]["mae"]["all"] if k != "all")
        rows.append((f"learned {variant} ({len(evals)} seed{'s' if len(evals) != 1 else ''})", evals))
    for b in baselines:
        if (root / b / "eval.json").exists():
            e = load(root / b / "eval.json")
            modes = modes or sorted(k for k in e["mae"]["all"] if k != "all")
            rows.append((b, [e]))
    modes = modes or []
    print("| scorer | MAE all | without explore | " + " | ".join(modes) + " | VOC |")
    print("|---" * (len(modes) + 4) + "|")
    for name, evals in rows:
        without = [(e.get("mae_without_explore") or {}).get("all") for e in evals]
        print(f"| {name} | " + " | ".join(mean_sd([e["mae"]["all"].get(m) for e in evals]) for m in ["all"])
              + f" | {mean_sd(without)} | " + " | ".join(mean_sd([e["mae"]["all"].get(m) for e in evals]) for m in modes)
              + f" | {mean_sd([e['voc'] for e in evals])} |")
    if rows and knn_reference(rows[0][1][0]):
        ref = knn_reference(rows[0][1][0])
        print("| kNN reference (H=2) | " + mean_sd([ref.get("all")]) + " | – | "
              + " | ".join(mean_sd([ref.get(m)]) for m in modes) + " | – |")
    return rows


def select(out, models, quiet=False):
    dirs = seed_dirs(out)
    best = None
    for variant in dict.fromkeys(variant_of(m) for m in models):
        values = []
        for d in dirs:
            for m in models:
                if variant_of(m) != variant:
                    continue
                path = d / m / "mpc.json"
                if not path.exists():
                    if quiet:
                        return None
                    sys.exit(f"steer_summary --select: {path} is missing: every model runs on every validation mpc.seed")
                values.append(load(path)["rows"]["learned"]["avg"])
        if not values or any(v is None for v in values):
            if quiet:
                return None
            sys.exit(f"steer_summary --select: {variant} measured nothing on some validation scenes")
        mean = sum(values) / len(values)
        if best is None or mean < best[1]:
            best = (variant, mean)
    if best is None:
        if quiet:
            return None
        sys.exit("steer_summary --select: no validation MPC run")
    return best[0] if quiet else print(best[0])


def colour_cue(test_dir, models):
    """The cup task on the test scenes as shipped (a white cup), with the cup red and with jittered
    colours: mean d_min ± se over the scenes, and the grasp count, per row."""
    variants = [("white cup", test_dir / "mpc"), ("red cup", test_dir / "mpc_red_cup"),
                ("jittered colours", test_dir / "mpc_jittered")]
    if not all((d / "baselines" / "mpc.json").exists() for _, d in variants):
        return
    print("\nThe colour cue: the cup task on the same scenes, mean d_min (m) ± se over the scenes, and "
          "episodes with a closed grasp:\n")
    print("| row | " + " | ".join(name for name, _ in variants) + " |\n|---" + "|---" * len(variants) + "|")

    def cell(run, row):
        r = run["rows"].get(row)
        if not r or not r.get("cup") or not r["cup"].get("d_min"):
            return "n/a"
        d = r["cup"]["d_min"]
        m = sum(d) / len(d)
        se = (sum((x - m) ** 2 for x in d) / (len(d) - 1) / len(d)) ** 0.5 if len(d) > 1 else float("nan")
        grasp = (r.get("outcomes") or {}).get("grasp")
        return f"{m:.3f} ± {se:.3f} (se)" + (f", grasp {grasp}" if grasp is not None else "")
    runs = {name: load(d / "baselines" / "mpc.json") for name, d in variants}
    for row in runs["white cup"]["rows"]:
        print(f"| {row} | " + " | ".join(cell(runs[name], row) for name, _ in variants) + " |")
    for m in models:
        learned = {name: load(d / m / "mpc.json") for name, d in variants if (d / m / "mpc.json").exists()}
        print(f"| learned {m} | " + " | ".join(cell(learned[name], "learned") if name in learned else "n/a"
                                              for name, _ in variants) + " |")
    print("\n(The white-cup column is the cup task of the three-task run above; its grasp count is over all "
          "three tasks, the other columns' over the cup alone.)")


def test(out, models, test_dir):
    mpc = test_dir / "mpc"
    base = load(mpc / "baselines" / "mpc.json")
    print(f"# The test set (experiments/steer/protocol.json; recipe {(test_dir / 'digest').read_text().strip()})\n")
    print(f"The variant the selection rule picked on the validation scenes: {variant_of(models[0])}, "
          f"{len(models)} trainer seed(s). Touched once for this recipe (experiments/steer/test_ledger.jsonl).")
    mpc_tables(out, models, mpc)
    print(f"\nTask outcomes over the {base['episodes']} scenes x {len(tasks_of(base))} tasks (episodes with a "
          "finger contact, a closed grasp on the object, a lift of 5 cm, the object placed, d_min below 3 cm):\n")
    print("| row | contact | grasp | lift | placed | d_min < 3 cm |\n|---|---|---|---|---|---|")
    for name, row in base["rows"].items():
        print(f"| {name} | " + " | ".join(outcome_cells(row)) + " |")
    for m in models:
        row = load(mpc / m / "mpc.json")["rows"]["learned"]
        print(f"| learned {m} | " + " | ".join(outcome_cells(row)) + " |")
    # Paired over the same scenes: each seed against random and constant (mpc_scenes.py), and the
    # seeds' mean against them.
    script = Path(__file__).with_name("mpc_scenes.py")
    for other in ("random", "constant"):
        if other not in base["rows"]:
            continue
        specs = [f"{mpc / 'baselines' / 'mpc.json'}:{other}"] + [f"{mpc / m / 'mpc.json'}:learned" for m in models]
        table = subprocess.run([sys.executable, str(script), *specs, "--label", other, *models],
                               check=True, capture_output=True, text=True).stdout
        print(f"\nPaired against {other}, over the same scenes (mpc_scenes.py):\n")
        print("\n".join(x for x in table.splitlines() if x.startswith(f"- ") and f" - {other}:" in x))
        learned = [load(mpc / m / "mpc.json")["rows"]["learned"]["scenes"] for m in models]
        mean_learned = [sum(v) / len(v) for v in zip(*learned)]
        diff = [a - b for a, b in zip(mean_learned, base["rows"][other]["scenes"])]
        lo, hi = bootstrap_interval(diff, lambda d: sum(d) / len(d))
        print(f"- the seeds' mean - {other}: {sum(diff) / len(diff):.3f}, 95% "
              + ("n/a" if lo is None else f"[{lo:.3f}, {hi:.3f}]")
              + " (bootstrap over the scenes, these trainer seeds fixed; the sd over seeds above is their spread)")
    colour_cue(test_dir, models)
    print("\nEvaluation on the test dataset, MAE and VOC, mean ± sd over trainer seeds:\n")
    evaluation_table(test_dir / "eval", models, ("constant",))
    print("\n95% bootstrap intervals over episodes (eval.json), per trainer seed:\n")
    print("| scorer | MAE all | without explore | VOC (success episodes) |\n|---|---|---|---|")

    def iv(pair):
        return "n/a" if not pair or pair[0] is None else f"[{pair[0]:.3f}, {pair[1]:.3f}]"
    for name in models + ["constant"]:
        path = test_dir / "eval" / name / "eval.json"
        if path.exists():
            e = load(path)
            without = (e.get("mae_without_explore_interval") or {}).get("all")
            print(f"| {name} | {iv(e['mae_interval']['all']['all'])} | {iv(without)} | {iv(e['voc_interval'])} |")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", type=Path)
    p.add_argument("models", nargs="+")
    p.add_argument("--select", action="store_true")
    p.add_argument("--test", type=Path)
    a = p.parse_args()
    if a.select:
        select(a.out, a.models)
    elif a.test:
        test(a.out, a.models, a.test)
    else:
        validation(a.out, a.models)


if __name__ == "__main__":
    main()
