#!/usr/bin/env python3
"""The RL environment's speed from Python beside the same loop in C++ (`densereward bench --rl`),
one core each, in one run: env steps per second and the binding's overhead.

    PYTHONPATH=build/python python tests/bench/rl_env_bench.py build/bin/densereward [--steps N] [--set KEY=VALUE ...]

Both loops step the same fixed actions, a_i(t) = sin(0.1 t + 1.3 i), and reset to the scene of seed
k + 1 after episode k. The Python loop runs through densereward.Env (gymnasium's API, numpy
observations and the info dict).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time


def python_loop(config, overrides, steps):
    import densereward
    env = densereward.Env(config, overrides=overrides)
    env.reset(seed=0)
    episode = 0
    t0 = time.perf_counter()
    for t in range(steps):
        a = [math.sin(0.1 * t + 1.3 * i) for i in range(4)]
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            episode += 1
            env.reset(seed=episode)
    return steps / (time.perf_counter() - t0)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("cli")
    p.add_argument("--config", default=None)
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--set", action="append", default=[], dest="overrides")
    p.add_argument("--core", type=int, default=0, help="the core both loops run on")
    p.add_argument("--repeat", type=int, default=3, help="alternating runs of each; the best of each is compared")
    args = p.parse_args()
    import densereward
    config = args.config or densereward.default_config()
    os.sched_setaffinity(0, {args.core})
    os.environ["LP_NUM_THREADS"] = "1"
    cpp, py = [], []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(args.repeat):
            cmd = [args.cli, "bench", config, "--rl", str(args.steps), "--out", out]
            for o in args.overrides:
                cmd += ["--set", o]
            subprocess.run(cmd, check=True, capture_output=True)
            with open(os.path.join(out, "bench_rl.json")) as f:
                cpp.append(json.load(f)["steps_per_second"])
            py.append(python_loop(config, args.overrides, args.steps))
    best_cpp, best_py = max(cpp), max(py)
    print(f"| loop | env steps per second (best of {args.repeat}; all) |\n|---|---|")
    print(f"| C++ (densereward bench --rl) | {best_cpp:.0f} ({', '.join(f'{x:.0f}' for x in cpp)}) |")
    print(f"| Python (densereward.Env) | {best_py:.0f} ({', '.join(f'{x:.0f}' for x in py)}) |")
    print(f"\nthe binding's overhead: {100 * (best_cpp / best_py - 1):.1f}% more time per step "
          f"({args.steps} steps, overrides {args.overrides or 'none'})")


if __name__ == "__main__":
    sys.exit(main())
