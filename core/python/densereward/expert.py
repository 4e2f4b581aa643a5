"""A scripted pick-and-lift expert for densereward.Env, from the privileged state: above the object,
down until the fingertips are around it, close, up. It succeeds on the can (its 3.5 cm grasp height
is the can's) and is what the tests drive the environment with and what experiments/rl_finetune
records its demonstrations from.

    stage = {}                      # one per episode: the expert's progress through its stages
    action = lift_expert(obs, stage)
"""
import numpy as np


def lift_expert(obs, stage, grasp_height=0.035, max_translation=0.02):
    """The action for `obs` (4 floats: the translation in [-1, 1], the gripper > 0 closes).
    `stage` is a dict the caller keeps across the steps of one episode."""
    ee, obj = obs["ee_pose"][:3].astype(float), obs["object_pose"][:3].astype(float)
    s = stage.setdefault("name", "above")
    if s == "above":
        target, grip = obj + [0, 0, 0.10], -1.0
        if np.linalg.norm(target - ee) < 0.01:
            stage["name"] = "down"
    elif s == "down":
        target, grip = obj + [0, 0, grasp_height], -1.0  # the fingertips around the object, the palm above it
        if np.linalg.norm(target - ee) < 0.008:
            stage["name"], stage["closing"] = "close", 0
    elif s == "close":
        target, grip = ee, 1.0
        stage["closing"] += 1
        if stage["closing"] >= 8:
            stage["name"] = "up"
    else:
        target, grip = ee + [0, 0, 0.02], 1.0
    return np.append(np.clip((target - ee) / max_translation, -1, 1), grip)
