"""DenseReward from Python: a thin front over the C++ core.

    import densereward, gymnasium
    cfg = densereward.Config("configs/rl.yaml", overrides=["rl.reward=dense"])   # checked, defaults filled
    data = densereward.Dataset("out/dataset")                                  # episodes as numpy arrays
    oracle = densereward.Scorer("oracle")                                      # any scorer plugin
    env = gymnasium.make("densereward/PickLift-v0")                            # or densereward.Env(...)

Config, Dataset and Scorer need numpy only; Env (and the gymnasium ids) need gymnasium
(pip install 'densereward[gym]'), imported when Env is first used.

Errors from the core arrive with their message: densereward.ConfigError (a ValueError) for what the
user can fix, densereward.RunError (a RuntimeError) for what went wrong while running.
"""
import os

from . import _paths
from ._densereward import Config, ConfigError, Dataset, RunError, Scorer, __version__
from .expert import lift_expert

__all__ = ["Config", "ConfigError", "Dataset", "Env", "RunError", "Scorer", "__version__", "default_config",
           "lift_expert"]


def default_config():
    """The packaged configs/rl.yaml (MuJoCo, the paper's table scene)."""
    return os.path.join(_paths.CONFIG_DIR, "rl.yaml")


def __getattr__(name):
    # Env imports gymnasium, which Config, Dataset and Scorer do not need.
    if name == "Env":
        from .env import Env
        return Env
    raise AttributeError(f"module 'densereward' has no attribute {name!r}")


# Pick-and-lift (the RL experiment's task) and pick-and-place, on configs/rl.yaml; keyword arguments
# of gymnasium.make go to Env (config, overrides, plugin_paths, render_mode). Registered when
# gymnasium is installed.
try:
    import gymnasium as _gymnasium
except ImportError:
    _gymnasium = None
if _gymnasium is not None:
    _gymnasium.register("densereward/PickLift-v0", entry_point="densereward.env:Env", kwargs={"goal": "lift"})
    _gymnasium.register("densereward/PickPlace-v0", entry_point="densereward.env:Env", kwargs={"goal": "place"})
