"""DenseReward from Python: a thin front over the C++ core.

    import densereward, gymnasium
    cfg = densereward.Config("configs/rl.yaml", overrides=["rl.reward=dense"])   # checked, defaults filled
    data = densereward.Dataset("out/dataset")                                  # episodes as numpy arrays
    oracle = densereward.Scorer("oracle")                                      # any scorer plugin
    env = gymnasium.make("densereward/PickLift-v0")                            # or densereward.Env(...)

Errors from the core arrive with their message: densereward.ConfigError (a ValueError) for what the
user can fix, densereward.RunError (a RuntimeError) for what went wrong while running.
"""
import gymnasium

from ._densereward import Config, ConfigError, Dataset, RunError, Scorer
from .env import Env, default_config
from .expert import lift_expert

__all__ = ["Config", "ConfigError", "Dataset", "Env", "RunError", "Scorer", "default_config", "lift_expert"]

# Pick-and-lift (the RL experiment's task) and pick-and-place, on configs/rl.yaml; keyword arguments
# of gymnasium.make go to Env (config, overrides, plugin_paths, render_mode).
gymnasium.register("densereward/PickLift-v0", entry_point="densereward.env:Env", kwargs={"goal": "lift"})
gymnasium.register("densereward/PickPlace-v0", entry_point="densereward.env:Env", kwargs={"goal": "place"})
