#!/usr/bin/env bash
# The Python bindings and densereward.Env (tests/python/rl_env_test.py) in the test virtual
# environment (scripts/python_env.sh): check_env, a vector env of 2, determinism, each reward on a
# scripted grasp (and the shortcuts no reward may pay), bad input, a short Stable-Baselines3 PPO run,
# and experiments/rl_finetune/finetune.py end to end on a tiny budget.
# Usage: rl_env_test.sh DENSEREWARD_BINARY SOURCE_DIR PYTHON_PACKAGE_DIR WORK_DIR
set -euo pipefail
cli=$1 src=$2 package=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
python=$(bash "$src/scripts/python_env.sh")
# One thread per process: the vector env's workers and torch share the test machine's cores.
export OMP_NUM_THREADS=1 LP_NUM_THREADS=1
PYTHONPATH="$package${PYTHONPATH:+:$PYTHONPATH}" "$python" "$src/tests/python/rl_env_test.py" "$src" "$work" "$cli"
