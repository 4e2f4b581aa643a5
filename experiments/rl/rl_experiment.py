#!/usr/bin/env python3
"""The dense-vs-sparse RL experiment: Stable-Baselines3 PPO learns pick-and-lift from the privileged
state (densereward.Env, configs/rl.yaml) with the same env-step budget and several seeds for each
reward, and a held-out evaluation of the deterministic policy every --eval-every steps.

    PYTHONPATH=build/python python experiments/rl/rl_experiment.py --out out/rl --model out/rl_model/model.pt

Rewards (--rewards):
  sparse   1 when the can is first held 5 cm up (the task's success), else 0
  oracle   dense: the dataset's label of the state (the oracle progress) every step
  learned  dense: the learned reward model's score every step (--model: its ONNX export, run by the
           `onnx` scorer; the model sees its camera, rendered by the env)
  ppo      the paper's PPO rule: sparse + beta * the learned model's score every chunk of 5 steps
           (beta = 5 / 100); with no --model, the oracle's
Success is the same for every reward: the sparse reward's event. Evaluation scenes are seeded by
hashing ("rl-eval", k), training scenes come from the env's own generator seeded by the run seed.
Writes DIR/runs/REWARD_SEED.json as each run ends (a rerun reuses them), then DIR/curves.json (every
evaluation), DIR/results.md (the table) and DIR/curves.png.
"""
import argparse
import hashlib
import json
import multiprocessing as mp
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def eval_seed(k):
    return int.from_bytes(hashlib.sha256(f"rl-eval/{k}".encode()).digest()[:8], "little") >> 11


def model_scorer(model):
    """The learned model in a process that holds PyTorch (Stable-Baselines3) runs as its ONNX export
    (the `onnx` scorer, OpenCV's DNN): the learned plugin's libtorch cannot share the process."""
    if not model.endswith(".onnx"):
        raise SystemExit(f"--model {model}: pass the model's ONNX export (densereward export onnx MODEL --out "
                         "MODEL.onnx); the learned plugin's libtorch cannot share a process with PyTorch")
    return ["rl.scorer=onnx", f"scorer.model={model}"]


def reward_overrides(reward, model):
    if reward == "sparse":
        return ["rl.reward=sparse"]
    if reward == "oracle":
        return ["rl.reward=dense", "rl.scorer=oracle"]
    if reward == "learned":
        return ["rl.reward=dense"] + model_scorer(model)
    if reward == "ppo":
        return ["rl.reward=ppo", "rl.chunk=5"] + (model_scorer(model) if model else ["rl.scorer=oracle"])
    raise SystemExit(f"unknown reward {reward!r} (sparse, oracle, learned, ppo)")


def run(job):
    """One training run; returns its evaluations."""
    import torch
    torch.set_num_threads(1)
    import densereward
    from gymnasium.wrappers import FlattenObservation
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    a = job["args"]
    base = [f"rl.tasks=[{a['task']}]", f"rl.max_steps={a['max_steps']}"]
    env = FlattenObservation(densereward.Env(a["config"], overrides=base + reward_overrides(job["reward"], a["model"])))
    # The evaluation env: the sparse reward (success only) on the same task, no scorer to pay for.
    eval_env = FlattenObservation(densereward.Env(a["config"], overrides=base + ["rl.reward=sparse"]))
    curve = []

    def evaluate(steps):
        successes, best_progress = 0, []
        for k in range(a["eval_episodes"]):
            obs, _ = eval_env.reset(seed=eval_seed(k))
            best = 0.0
            while True:
                action, _ = model.predict(obs, deterministic=True)
                obs, _, term, trunc, info = eval_env.step(action)
                best = max(best, info["progress"])
                if term or trunc:
                    break
            successes += bool(info["success"])
            best_progress.append(best)
        curve.append({"steps": steps, "success_rate": successes / a["eval_episodes"],
                      "max_progress": float(np.mean(best_progress)), "wall_s": time.time() - t0})
        print(f"{job['reward']} seed {job['seed']}: {steps} steps, success {successes}/{a['eval_episodes']}, "
              f"mean max progress {np.mean(best_progress):.3f} ({time.time() - t0:.0f} s)", flush=True)

    class Every(BaseCallback):
        def __init__(self):
            super().__init__()
            self.next = a["eval_every"]

        def _on_step(self):
            if self.num_timesteps >= self.next:
                evaluate(self.num_timesteps)
                self.next += a["eval_every"]
            return True

    t0 = time.time()
    model = PPO("MlpPolicy", env, n_steps=1024, batch_size=256, seed=job["seed"], device="cpu", verbose=0)
    evaluate(0)
    model.learn(total_timesteps=a["steps"], callback=Every())
    result = {"reward": job["reward"], "seed": job["seed"], "curve": curve, "wall_s": time.time() - t0, "args": a}
    # Kept by the run itself as it ends (a rerun with the same arguments reuses it).
    with open(job["path"] + ".tmp", "w") as f:
        json.dump(result, f)
    os.replace(job["path"] + ".tmp", job["path"])
    return result


def table(results, rewards, budget):
    lines = ["| reward | seeds | success rate at the end (mean +- sd) | best success rate (mean) | "
             "mean max progress at the end (mean +- sd) | wall s per run |", "|---|---|---|---|---|---|"]
    for r in rewards:
        runs = [x for x in results if x["reward"] == r]
        if not runs:
            continue
        end = np.array([x["curve"][-1]["success_rate"] for x in runs])
        best = np.array([max(c["success_rate"] for c in x["curve"]) for x in runs])
        prog = np.array([x["curve"][-1]["max_progress"] for x in runs])
        sd = f" +- {end.std(ddof=1):.2f}" if len(runs) > 1 else ""
        psd = f" +- {prog.std(ddof=1):.3f}" if len(runs) > 1 else ""
        lines.append(f"| {r} | {len(runs)} | {end.mean():.2f}{sd} | {best.mean():.2f} | {prog.mean():.3f}{psd} | "
                     f"{np.mean([x['wall_s'] for x in runs]):.0f} |")
    return "\n".join(lines) + f"\n\nBudget: {budget} env steps per run.\n"


def plot(results, rewards, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for r in rewards:
        runs = [x for x in results if x["reward"] == r]
        if not runs:
            continue
        steps = np.array([c["steps"] for c in runs[0]["curve"]])
        for ax, key in zip(axes, ["success_rate", "max_progress"]):
            ys = np.array([[c[key] for c in x["curve"]] for x in runs])
            m, lo, hi = ys.mean(0), ys.min(0), ys.max(0)
            line, = ax.plot(steps, m, label=f"{r} ({len(runs)} seeds)")
            ax.fill_between(steps, lo, hi, color=line.get_color(), alpha=0.2)
    axes[0].set_ylabel("success rate (held-out scenes)")
    axes[1].set_ylabel("mean max progress (held-out scenes)")
    for ax in axes:
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle("PPO on pick-and-lift: mean over seeds, band = min..max")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True)
    p.add_argument("--config", default=None, help="pipeline config with an rl: section (default: the packaged rl.yaml)")
    p.add_argument("--model", default="", help="the learned reward model's ONNX export (`densereward export onnx`)")
    p.add_argument("--rewards", default="sparse,oracle,learned,ppo")
    p.add_argument("--seeds", default="0,1")
    p.add_argument("--steps", type=int, default=50000, help="env steps per run")
    p.add_argument("--eval-every", type=int, default=10000)
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--task", default="can")
    p.add_argument("--max-steps", type=int, default=100)
    p.add_argument("--jobs", type=int, default=max(1, os.cpu_count() or 1))
    args = p.parse_args()
    import densereward
    rewards = args.rewards.split(",")
    if any(r == "learned" for r in rewards) and not args.model:
        raise SystemExit("--rewards learned needs --model FILE (a `densereward train` model)")
    for r in rewards:
        reward_overrides(r, args.model)
    a = {"config": args.config or densereward.default_config(), "model": args.model, "steps": args.steps,
         "eval_every": args.eval_every, "eval_episodes": args.eval_episodes, "task": args.task,
         "max_steps": args.max_steps}
    jobs = [{"reward": r, "seed": int(s), "args": a} for r in rewards for s in args.seeds.split(",")]
    runs_dir = os.path.join(args.out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    t0 = time.time()
    # Each run's result is kept as it ends (DIR/runs/REWARD_SEED.json); a rerun with the same
    # arguments reuses them and runs only what is missing.
    def path(job):
        return os.path.join(runs_dir, f"{job['reward']}_{job['seed']}.json")

    for job in jobs:
        job["path"] = path(job)

    results, todo = {}, []
    for job in jobs:
        if os.path.exists(path(job)):
            with open(path(job)) as f:
                kept = json.load(f)
            if kept.get("args") == a:
                results[path(job)] = kept
                continue
        todo.append(job)
    if results:
        print(f"reusing {len(results)} finished runs from {runs_dir}", flush=True)
    with ProcessPoolExecutor(args.jobs, mp_context=mp.get_context("spawn")) as pool:
        futures = {pool.submit(run, job): job for job in todo}
        for done in as_completed(futures):
            results[path(futures[done])] = done.result()  # a failed run (or a dead worker) raises here
    results = [results[path(job)] for job in jobs]
    with open(os.path.join(args.out, "curves.json"), "w") as f:
        json.dump({"args": a, "seeds": args.seeds, "results": results, "wall_s": time.time() - t0}, f, indent=1)
    md = table(results, rewards, args.steps)
    md += (f"Wall time: the {len(jobs)} runs took {sum(x['wall_s'] for x in results):.0f} s of process time in all; "
           f"this invocation {time.time() - t0:.0f} s on {args.jobs} processes"
           f"{' (the rest reused from ' + runs_dir + ')' if len(todo) < len(jobs) else ''}.\n")
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(md)
    plot(results, rewards, os.path.join(args.out, "curves.png"))
    print(md)
    if all(x["curve"][-1]["success_rate"] == 0 for x in results):
        print("note: no run succeeded at the end; the table is the finding", file=sys.stderr)


if __name__ == "__main__":
    main()
