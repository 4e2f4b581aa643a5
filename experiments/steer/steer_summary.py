#!/usr/bin/env python3
"""The tables of experiments/steer/steer_experiment.sh: MPC d_min and evaluation MAE, mean +- sd over
trainer seeds, from the JSON files the product wrote. Usage: steer_summary.py OUT MODEL..."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "common"))
from stats import mean_sd  # noqa: E402


def main():
    out = Path(sys.argv[1])
    models = sys.argv[2:]
    archs = sorted({m.split("_seed")[0] for m in models})
    base = json.loads((out / "mpc" / "baselines" / "mpc.json").read_text())
    tasks = [t for t, v in next(iter(base["rows"].values())).items() if isinstance(v, dict)]  # the rest are totals
    print("# Does the learned reward model steer? (experiments/steer/steer_experiment.sh)\n")
    print(f"MPC, mean d_min (m) over {base['episodes']} episodes per task of {base['steps']} steps; "
          "learned rows: mean ± sd over trainer seeds of the per-seed means. Lower is better.\n")
    print("| row | " + " | ".join(tasks) + " | Avg | mean score spread per step |")
    print("|---" * (len(tasks) + 3) + "|")
    for name, row in base["rows"].items():
        cells = [mean_sd([row[t]["mean"]]) for t in tasks]  # null (n/a) for a row that scored nothing
        spread = row.get("mean_spread")
        print(f"| {name} | " + " | ".join(cells) + f" | {mean_sd([row['avg']])} | "
              + (f"{spread:.4f}" if spread is not None else "n/a") + " |")
    for arch in archs:
        runs = [json.loads((out / "mpc" / m / "mpc.json").read_text())["rows"]["learned"]
                for m in models if m.startswith(arch + "_") and (out / "mpc" / m / "mpc.json").exists()]
        if not runs:
            continue
        cells = [mean_sd([r[t]["mean"] for r in runs]) for t in tasks]
        print(f"| learned {arch} ({len(runs)} seed{'s' if len(runs) != 1 else ''}) | " + " | ".join(cells) + f" | {mean_sd([r['avg'] for r in runs])} | "
              + mean_sd([r.get("mean_spread") for r in runs]) + " |")
    print("\nEvaluation on the test set (another run seed: no scene shared with training), MAE (lower is "
          "better) beside the label floor of the same history, VOC on success episodes (higher is better).\n")
    modes = None
    rows = []
    for arch in archs:
        evals = [json.loads((out / "eval" / m / "eval.json").read_text())
                 for m in models if m.startswith(arch + "_") and (out / "eval" / m / "eval.json").exists()]
        if not evals:
            continue
        modes = modes or sorted(k for k in evals[0]["mae"]["all"] if k != "all")
        floor = evals[0].get("label_floor") or {}
        rows.append((f"learned {arch} ({len(evals)} seed{'s' if len(evals) != 1 else ''})", [mean_sd([e["mae"]["all"].get(m) for e in evals]) for m in ["all"] + modes],
                     mean_sd([e["voc"] for e in evals]), floor))
    for b in ("time_linear", "constant"):
        p = out / "eval" / b / "eval.json"
        if p.exists():
            e = json.loads(p.read_text())
            modes = modes or sorted(k for k in e["mae"]["all"] if k != "all")
            rows.append((b, [mean_sd([e["mae"]["all"].get(m)]) for m in ["all"] + modes], mean_sd([e["voc"]]),
                         e.get("label_floor") or {}))
    print("| scorer | MAE all | " + " | ".join(modes or []) + " | VOC |")
    print("|---" * (len(modes or []) + 3) + "|")
    for name, cells, voc, _ in rows:
        print(f"| {name} | " + " | ".join(cells) + f" | {voc} |")
    if rows and rows[0][3]:
        floor = rows[0][3]
        print("| label floor (H=2) | " + " | ".join(mean_sd([floor.get(m)]) for m in ["all"] + (modes or [])) + " | – |")


if __name__ == "__main__":
    main()
