#!/usr/bin/env python3
"""Dense rewards that improve a pretrained policy: a behaviour-cloned base policy for pick-and-lift
(densereward.Env, configs/rl.yaml, privileged state), fine-tuned with Stable-Baselines3's PPO warm
started from its weights, the same env-step budget and hyperparameters for every reward row.

    PYTHONPATH=build/python python experiments/rl_finetune/finetune.py --out out/rl_finetune \
        --demos 50 --seeds 0,1,2,3,4 --steps 40000 --eval-every 10000 --eval-scenes 50 \
        --split test --test-set test2 --model MODEL.onnx --model-dataset MODEL_DATASET

Steps:
  demos   the package's scripted pick-and-lift expert (densereward.lift_expert), with Gaussian action noise,
          on demonstration scenes; its successful episodes are the demonstrations (--demos of them)
  bc      an MLP (--hidden, tanh) regressed on the demonstrations' (observation, action) pairs; saved
          with its observation and action sizes, refused by an env of other sizes
  rows    sparse            the task's success (1 once), nothing else
          shaped_learned    sparse + potential-based shaping on the learned model's score (--model,
                            its ONNX export), scored every --score-every steps
          shaped_oracle     sparse + potential-based shaping on the dataset's label (the ceiling)
          ppo_learned       the paper's PPO rule with the learned model (chunk --score-every)
          (without --model the learned rows are skipped, and said so)
  ppo     warm-started from the BC net; with --critic-warmup N, only the critic learns for N steps
  eval    the deterministic policy on --eval-scenes held-out scenes at step 0 (the BC policy) and every
          --eval-every steps: success (the lift goal), grasp (the label's holding at any step), the
          best progress; a 95% Wilson interval per checkpoint and a t interval over the seeds.

Scenes: demonstration, validation and test scene seeds are hashed from ("rl-finetune/demo", k),
("rl-finetune/val", k) and ("rl-finetune/test", k); PPO's training scenes from ("rl-finetune/train",
run seed, k). The script refuses to start when any two of these sets, or the reward model's training
scenes (--model-dataset, the dataset the model was trained on), share a scene. --split val evaluates
on the validation scenes (every choice: demos, budget, learning rate); --split test once, with the
final recipe, on the test set named by --test-set (the hash's kind: a set once seen is replaced by a
new name, never reused for another recipe).

Writes OUT/demos.npz, OUT/bc.pt, OUT/runs/ROW_SEED.json as each run ends (a rerun reuses them),
OUT/results.json, OUT/results.md and OUT/curves.png.
"""
import argparse
import hashlib
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

ROWS = ("sparse", "shaped_learned", "shaped_oracle", "ppo_learned")


def hashed_seed(*parts):
    text = "/".join(str(p) for p in parts)
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little") >> 11


def scene_seeds(kind, n, run=None):
    return [hashed_seed("rl-finetune", kind, k) if run is None else hashed_seed("rl-finetune", kind, run, k)
            for k in range(n)]


def env_overrides(args):
    return [f"rl.tasks=[{args.task}]", f"rl.max_steps={args.max_steps}", "rl.goal=lift"]


def row_overrides(row, args):
    def learned():
        if not args.model.endswith(".onnx"):
            raise SystemExit(f"--model {args.model}: pass the model's ONNX export (densereward export onnx MODEL "
                             "--out MODEL.onnx); the learned plugin's libtorch cannot share a process with PyTorch")
        return ["rl.scorer=onnx", f"scorer.model={args.model}"]
    shaped = ["rl.reward=shaped", f"rl.gamma={args.gamma}", f"rl.shaping_lambda={args.shaping_lambda}",
              f"rl.score_every={args.score_every}"]
    if row == "sparse":
        return ["rl.reward=sparse"]
    if row == "shaped_oracle":
        return shaped + ["rl.scorer=oracle"]
    if row == "shaped_learned":
        return shaped + learned()
    if row == "ppo_learned":
        return ["rl.reward=ppo", f"rl.chunk={args.score_every}"] + learned()
    raise SystemExit(f"unknown row {row!r} ({', '.join(ROWS)})")


def model_training_scenes(dataset):
    """The scene seeds of the episodes a reward model was trained on."""
    import densereward
    data = densereward.Dataset(dataset)
    return {int(data[i]["seed"]) for i in range(len(data))}


def eval_kind(args):
    return "val" if args.split == "val" else args.test_set


def scene_sets(args, eval_seeds, train):
    other = args.test_set if args.split == "val" else "val"
    sets = {"demonstration": set(scene_seeds("demo", 10 * args.demos)), eval_kind(args): set(eval_seeds),
            other: set(scene_seeds(other, args.eval_scenes))}
    for s, t in train.items():
        sets[f"training (run {s})"] = set(t)
    if args.model_dataset:
        sets["reward model's training"] = model_training_scenes(args.model_dataset)
    return sets


def refuse_shared(sets):
    """Two sets that share a scene are refused (runs' training scenes may share among themselves)."""
    names = list(sets)
    for i, x in enumerate(names):
        for y in names[i + 1:]:
            shared = sets[x] & sets[y]
            if shared and not (x.startswith("training") and y.startswith("training")):
                raise SystemExit(f"the {x} and {y} scenes share {len(shared)} seeds (e.g. {sorted(shared)[0]}): refused")


def flat(obs):
    """The state the base policy acts from: joints, the hand's pose, the object's (rl.privileged)."""
    return np.concatenate([obs[k] for k in ("joint_state", "ee_pose", "object_pose") if k in obs]).astype(np.float32)


# ---------------------------------------------------------------------------------------------
# The demonstrations: the package's scripted expert (densereward.lift_expert), with noise.

def collect_demos(args, log):
    import densereward
    env = densereward.Env(args.config, overrides=env_overrides(args) + ["rl.reward=sparse"])
    rng = np.random.default_rng(0)
    obs_list, act_list, used, tried = [], [], [], 0
    for seed in scene_seeds("demo", 10 * args.demos):
        if len(used) == args.demos:
            break
        tried += 1
        obs, _ = env.reset(seed=seed)
        stage, o, a = {}, [], []
        while True:
            action = np.clip(densereward.lift_expert(obs, stage) + rng.normal(0, args.demo_noise, 4) * [1, 1, 1, 0], -1, 1)
            o.append(flat(obs))
            a.append(action.astype(np.float32))
            obs, _, term, trunc, info = env.step(action)
            if term or trunc:
                break
        if info["success"]:
            obs_list += o
            act_list += a
            used.append(seed)
    if len(used) < args.demos:
        raise SystemExit(f"the expert succeeded in {len(used)} of {tried} demonstration scenes, fewer than --demos {args.demos}")
    log(f"demos: {len(used)} successful of {tried} tried, {len(obs_list)} (observation, action) pairs")
    return np.stack(obs_list), np.stack(act_list), used


# ---------------------------------------------------------------------------------------------
# The base policy: behaviour cloning, a small trainer (the env's action space from its state).

class BcPolicy:
    """An MLP with SB3's MlpPolicy actor layout (Linear-Tanh x 2, then a linear action head), so that
    its weights warm-start PPO's actor exactly."""

    def __init__(self, obs_size, act_size, hidden, mean=None, std=None):
        import torch.nn as nn
        self.obs_size, self.act_size, self.hidden = obs_size, act_size, hidden
        self.net = nn.Sequential(nn.Linear(obs_size, hidden), nn.Tanh(), nn.Linear(hidden, hidden), nn.Tanh(),
                                 nn.Linear(hidden, act_size))
        self.mean = np.zeros(obs_size, np.float32) if mean is None else mean
        self.std = np.ones(obs_size, np.float32) if std is None else std

    def save(self, path):
        import torch
        torch.save({"obs_size": self.obs_size, "act_size": self.act_size, "hidden": self.hidden,
                    "mean": self.mean, "std": self.std, "state": self.net.state_dict()}, path)

    @staticmethod
    def load(path, env=None):
        import torch
        d = torch.load(path, weights_only=False)
        p = BcPolicy(d["obs_size"], d["act_size"], d["hidden"], d["mean"], d["std"])
        p.net.load_state_dict(d["state"])
        if env is not None:
            p.check(env)
        return p

    def check(self, env):
        """A policy for another observation or action size than the env's is refused, naming both."""
        obs_size = flat(env.observation_space.sample()).shape[0]
        act_size = env.action_space.shape[0]
        if (obs_size, act_size) != (self.obs_size, self.act_size):
            raise ValueError(f"the base policy takes {self.obs_size} observation values and gives {self.act_size} "
                             f"actions; this environment has {obs_size} and {act_size}")

    def act(self, obs):
        import torch
        x = torch.as_tensor((flat(obs) - self.mean) / self.std)[None]
        with torch.no_grad():
            return np.clip(self.net(x)[0].numpy(), -1, 1)


def train_bc(obs, act, args, log):
    import torch
    torch.manual_seed(0)
    mean, std = obs.mean(0), obs.std(0) + 1e-3
    p = BcPolicy(obs.shape[1], act.shape[1], args.hidden, mean.astype(np.float32), std.astype(np.float32))
    x, y = torch.as_tensor((obs - mean) / std, dtype=torch.float32), torch.as_tensor(act)
    opt = torch.optim.Adam(p.net.parameters(), lr=1e-3)
    g = torch.Generator().manual_seed(0)
    for it in range(args.bc_iterations):
        idx = torch.randint(0, len(x), (256,), generator=g)
        loss = ((p.net(x[idx]) - y[idx]) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    log(f"bc: {args.bc_iterations} iterations, final batch MSE {loss.item():.4f}")
    return p


# ---------------------------------------------------------------------------------------------
# Evaluation and fine-tuning.

def state_env(env, mean, std, scene_seeds=None):
    """`env` observed as the BC net sees it (flattened, standardised by the demonstrations'
    statistics), so PPO's copy of the net sees the same inputs; with `scene_seeds`, every reset
    takes the next of them (the hashed training scenes)."""
    import gymnasium
    seeds = iter(scene_seeds) if scene_seeds is not None else None

    class StateEnv(gymnasium.ObservationWrapper):
        def __init__(self):
            super().__init__(env)
            self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, mean.shape, np.float32)

        def reset(self, **kw):
            if seeds is not None:
                kw["seed"] = next(seeds)
            return super().reset(**kw)

        def observation(self, obs):
            return ((flat(obs) - mean) / std).astype(np.float32)
    return StateEnv()


def wilson(k, n, z=1.96):
    if n == 0:
        return None
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return [max(0.0, c - h), min(1.0, c + h)]


def evaluate(act, env, seeds):
    """`act(normalised observation)` on each scene, deterministic: success, grasp, best progress."""
    success = grasp = 0
    progress = []
    for seed in seeds:
        obs, info = env.reset(seed=seed)
        best, held = info["progress"], False
        while True:
            obs, _, term, trunc, info = env.step(act(obs))
            best, held = max(best, info["progress"]), held or info["holding"]
            if term or trunc:
                break
        success += bool(info["success"])
        grasp += held
        progress.append(best)
    n = len(seeds)
    return {"success": success / n, "success_ci95": wilson(success, n), "grasp": grasp / n,
            "best_progress": float(np.mean(progress)), "scenes": n}


def finetune(job):
    """One PPO run warm-started from the BC weights; returns its evaluations."""
    import torch
    torch.set_num_threads(1)
    import densereward
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    a = argparse.Namespace(**job["args"])
    bc = BcPolicy.load(job["bc"])
    core = densereward.Env(a.config, overrides=env_overrides(a) + row_overrides(job["row"], a))
    bc.check(core)
    env = state_env(core, bc.mean, bc.std, job["train_seeds"])
    eval_env = state_env(densereward.Env(a.config, overrides=env_overrides(a) + ["rl.reward=sparse"]), bc.mean, bc.std)
    model = PPO("MlpPolicy", env, learning_rate=a.lr, n_steps=a.n_steps, batch_size=a.batch_size, n_epochs=a.n_epochs,
                gamma=a.gamma, ent_coef=0.0, seed=job["seed"], device="cpu", verbose=0,
                policy_kwargs={"net_arch": {"pi": [a.hidden, a.hidden], "vf": [a.hidden, a.hidden]},
                               "log_std_init": a.log_std_init})
    # The warm start: the actor's two hidden layers and its action head are the BC net's.
    pi = model.policy.mlp_extractor.policy_net
    with torch.no_grad():
        pi[0].weight.copy_(bc.net[0].weight), pi[0].bias.copy_(bc.net[0].bias)
        pi[2].weight.copy_(bc.net[2].weight), pi[2].bias.copy_(bc.net[2].bias)
        model.policy.action_net.weight.copy_(bc.net[4].weight), model.policy.action_net.bias.copy_(bc.net[4].bias)

    def act(obs):
        return model.predict(obs, deterministic=True)[0]
    curve = []
    start = time.time()

    def checkpoint(steps):
        e = evaluate(act, eval_env, job["eval_seeds"])
        e.update(steps=steps, wall_s=round(time.time() - start, 1))
        curve.append(e)

    class Every(BaseCallback):
        def _on_step(self):
            if self.num_timesteps % a.eval_every == 0:
                checkpoint(self.num_timesteps)
            return True
    checkpoint(0)
    # Critic warm-up: for the first --critic-warmup steps only the value function learns (the
    # actor's weights and its log-std frozen), so that the first policy updates use a critic that
    # knows the BC policy's returns instead of a random one.
    actor = list(pi.parameters()) + list(model.policy.action_net.parameters()) + [model.policy.log_std]
    warmup = min(a.critic_warmup, a.steps)
    if warmup > 0:
        for q in actor:
            q.requires_grad_(False)
        model.learn(total_timesteps=warmup, callback=Every())
        for q in actor:
            q.requires_grad_(True)
    if a.steps > warmup:
        model.learn(total_timesteps=a.steps - warmup, callback=Every(), reset_num_timesteps=warmup == 0)
    if curve[-1]["steps"] != a.steps:
        checkpoint(a.steps)
    return {"row": job["row"], "seed": job["seed"], "curve": curve, "wall_s": round(time.time() - start, 1)}


# ---------------------------------------------------------------------------------------------

def recorded(args):
    """The options as results.json keeps them: paths inside the repository relative to its root, so a
    committed result names no machine's folders."""
    root = os.path.realpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    out = dict(vars(args))
    for key in ("config", "model", "model_dataset", "out"):
        path = out.get(key)
        if path and os.path.isabs(path) and os.path.realpath(path).startswith(root + os.sep):
            out[key] = os.path.relpath(os.path.realpath(path), root)
    return out


def t95(dof):
    """The two-sided 95% quantile of Student's t with `dof` degrees of freedom."""
    from scipy.stats import t
    return float(t.ppf(0.975, dof))


def summarise(runs, rows, args):
    out, lines = {}, []
    lines.append(f"| row | seeds | step 0 (BC) success | final success (mean, 95% t interval over seeds) | "
                 f"final - sparse, paired by seed (mean, 95% t) | final grasp | final best progress | "
                 f"steps to reach sparse's final rate |")
    lines.append("|---|---|---|---|---|---|---|---|")
    sparse_by_seed = {r["seed"]: r["curve"][-1]["success"] for r in runs if r["row"] == "sparse"}
    sparse_final = None
    for row in rows:
        rs = [r for r in runs if r["row"] == row]
        if not rs:
            continue
        steps = [c["steps"] for c in rs[0]["curve"]]
        succ = np.array([[c["success"] for c in r["curve"]] for r in rs])
        grasp = np.array([[c["grasp"] for c in r["curve"]] for r in rs])
        prog = np.array([[c["best_progress"] for c in r["curve"]] for r in rs])
        n = len(rs)
        sd = succ.std(0, ddof=1) if n > 1 else np.zeros(len(steps))
        half = t95(n - 1) * sd / math.sqrt(n) if n > 1 else np.full(len(steps), np.nan)
        out[row] = {"steps": steps, "success_mean": succ.mean(0).tolist(), "success_ci95_half": half.tolist(),
                    "grasp_mean": grasp.mean(0).tolist(), "best_progress_mean": prog.mean(0).tolist(),
                    "seeds": [r["seed"] for r in rs], "wall_s": [r["wall_s"] for r in rs]}
        if row == "sparse":
            sparse_final = succ.mean(0)[-1]
        reach = "n/a"
        if sparse_final is not None:
            hit = [s for s, m in zip(steps, succ.mean(0)) if m >= sparse_final]
            reach = str(hit[0]) if hit else "not reached"
        lo, hi = max(0.0, succ.mean(0)[-1] - half[-1]), min(1.0, succ.mean(0)[-1] + half[-1])  # a rate stays in [0, 1]
        # The rows share their seeds' training scenes and PPO seeds: a paired difference removes the
        # seed's own luck, which dominates the spread.
        diffs = [r["curve"][-1]["success"] - sparse_by_seed[r["seed"]] for r in rs if r["seed"] in sparse_by_seed]
        paired = "n/a"
        if row != "sparse" and len(diffs) > 1:
            d, dh = float(np.mean(diffs)), t95(len(diffs) - 1) * float(np.std(diffs, ddof=1)) / math.sqrt(len(diffs))
            out[row]["paired_difference"] = {"mean": d, "ci95_half": dh, "seeds": len(diffs)}
            paired = f"{d:+.3f} [{d - dh:+.3f}, {d + dh:+.3f}]"
        lines.append(f"| {row} | {n} | {succ.mean(0)[0]:.3f} | {succ.mean(0)[-1]:.3f} [{lo:.3f}, {hi:.3f}] | {paired} | "
                     f"{grasp.mean(0)[-1]:.3f} | {prog.mean(0)[-1]:.3f} | {reach} |")
    return out, "\n".join(lines) + "\n"


def plot(summary, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for row, s in summary.items():
        x, m, h = np.array(s["steps"]), np.array(s["success_mean"]), np.array(s["success_ci95_half"])
        axes[0].plot(x, m, marker="o", label=row)
        axes[0].fill_between(x, np.clip(m - h, 0, 1), np.clip(m + h, 0, 1), alpha=0.2)
        axes[1].plot(x, s["grasp_mean"], marker="o", label=row)
    axes[0].set(xlabel="PPO env steps", ylabel="held-out success (mean, 95% t interval over seeds)", ylim=(0, 1))
    axes[1].set(xlabel="PPO env steps", ylabel="held-out grasp rate (mean over seeds)", ylim=(0, 1))
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True)
    p.add_argument("--config", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "configs", "rl.yaml"))
    p.add_argument("--task", default="can")
    p.add_argument("--max-steps", type=int, default=100)
    p.add_argument("--demos", type=int, default=10)
    p.add_argument("--demo-noise", type=float, default=0.3, help="sd of the Gaussian noise on the expert's translations")
    p.add_argument("--hidden", type=int, default=64)
    p.add_argument("--bc-iterations", type=int, default=3000)
    p.add_argument("--rows", default=",".join(ROWS))
    p.add_argument("--seeds", default="0,1,2,3,4")
    p.add_argument("--steps", type=int, default=30000)
    p.add_argument("--eval-every", type=int, default=10000)
    p.add_argument("--eval-scenes", type=int, default=50)
    p.add_argument("--split", choices=("val", "test"), default="val")
    p.add_argument("--test-set", default="test", help="name of the test scenes (a new name for each recipe tested)")
    p.add_argument("--model", default="", help="the learned reward model's ONNX export (rows *_learned)")
    p.add_argument("--model-dataset", default="", help="the dataset the model was trained on: its scenes must not be evaluated")
    p.add_argument("--score-every", type=int, default=5)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--shaping-lambda", type=float, default=1.0)
    p.add_argument("--lr", type=float, default=1e-4)
    p.add_argument("--n-steps", type=int, default=1000)
    p.add_argument("--batch-size", type=int, default=250)
    p.add_argument("--n-epochs", type=int, default=5)
    p.add_argument("--log-std-init", type=float, default=-1.0)
    p.add_argument("--critic-warmup", type=int, default=0, help="env steps at the start in which only the critic learns")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--bc-only", action="store_true", help="evaluate the base policy alone and stop")
    args = p.parse_args()
    os.makedirs(os.path.join(args.out, "runs"), exist_ok=True)
    t0 = time.time()

    def log(msg):
        print(f"[{time.time() - t0:7.1f} s] {msg}", flush=True)

    rows = [r.strip() for r in args.rows.split(",") if r.strip()]
    for r in rows:
        if r not in ROWS:
            raise SystemExit(f"--rows: unknown row {r!r} ({', '.join(ROWS)})")
    if not args.model:
        skipped = [r for r in rows if r.endswith("_learned")]
        if skipped:
            log(f"no --model: rows {', '.join(skipped)} skipped")
        rows = [r for r in rows if not r.endswith("_learned")]
    seeds = [int(s) for s in args.seeds.split(",")]
    eval_seeds = scene_seeds(eval_kind(args), args.eval_scenes)
    train = {s: scene_seeds("train", args.steps + 1, run=s) for s in seeds}  # an episode takes a step at least
    refuse_shared(scene_sets(args, eval_seeds, train))
    log(f"scenes: {10 * args.demos} demonstration candidates, {len(eval_seeds)} {eval_kind(args)}, "
        f"{args.steps + 1} training per run{', the reward model' + chr(39) + 's training' if args.model_dataset else ''}: disjoint")

    import torch
    torch.set_num_threads(1)
    import densereward
    bc_path = os.path.join(args.out, "bc.pt")
    obs, act, used = collect_demos(args, log)
    np.savez(os.path.join(args.out, "demos.npz"), obs=obs, act=act, seeds=np.array(used, dtype=np.uint64))
    bc = train_bc(obs, act, args, log)
    bc.save(bc_path)
    if args.bc_only:  # how good the base policy is, alone (choose --demos with it on --split val)
        env = state_env(densereward.Env(args.config, overrides=env_overrides(args) + ["rl.reward=sparse"]),
                        bc.mean, bc.std)
        e = evaluate(lambda o: np.clip(bc.net(torch.as_tensor(o)[None])[0].detach().numpy(), -1, 1), env, eval_seeds)
        json.dump(e, open(os.path.join(args.out, "bc_eval.json"), "w"))
        log(f"bc alone, {args.demos} demonstrations, {eval_kind(args)} scenes: success {e['success']:.2f} "
            f"(95% Wilson {e['success_ci95'][0]:.2f}-{e['success_ci95'][1]:.2f}), grasp {e['grasp']:.2f}")
        return

    # Seed by seed, every row of a seed before the next seed's: a run cut short still leaves whole
    # seeds, which the paired differences need.
    jobs, runs = [], []
    for s in seeds:
        for row in rows:
            path = os.path.join(args.out, "runs", f"{row}_{s}.json")
            if os.path.exists(path):
                runs.append(json.load(open(path)))
                continue
            jobs.append({"row": row, "seed": s, "args": vars(args), "bc": bc_path, "eval_seeds": eval_seeds,
                         "train_seeds": train[s], "path": path})
    log(f"{len(jobs)} runs to do ({len(runs)} reused), {args.workers} at a time")
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        futures = {pool.submit(finetune, j): j for j in jobs}
        for f in as_completed(futures):
            r = f.result()
            json.dump(r, open(futures[f]["path"], "w"))
            runs.append(r)
            c = r["curve"]
            log(f"{r['row']} seed {r['seed']}: success {c[0]['success']:.2f} -> {c[-1]['success']:.2f}, "
                f"grasp {c[0]['grasp']:.2f} -> {c[-1]['grasp']:.2f} ({r['wall_s']:.0f} s)")
    summary, table = summarise(runs, rows, args)
    json.dump({"args": recorded(args), "rows": summary, "wall_s": round(time.time() - t0, 1)},
              open(os.path.join(args.out, "results.json"), "w"), indent=1)
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(f"{eval_kind(args)} scenes: {args.eval_scenes}; {args.steps} PPO env steps per run; {args.demos} demonstrations\n\n")
        f.write(table)
    plot(summary, os.path.join(args.out, "curves.png"))
    print(table)
    log("done")


if __name__ == "__main__":
    main()
