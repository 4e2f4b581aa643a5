"""densereward.Env: the Gymnasium environment over any physics backend plugin (core/rl/rl_env.h).

Actions: 4 floats in [-1, 1], the end-effector translation (times rl.max_translation metres per
axis, orientation held) and a gripper command (> 0 closes, <= 0 opens). Out-of-bound values are
clipped (info["action_clipped"]) or refused with rl.out_of_bounds=error; non-finite ones raise
ValueError. Observations: a dict of float32 "joint_state" (arm positions, arm velocities, gripper
opening), "ee_pose" and, with rl.privileged, "object_pose" (position, then quaternion w x y z), and
one (size, size, 3) uint8 image per camera of rl.cameras, under its name. The reward is rl.reward's
(sparse, shaped, dense, ppo, dsrl; configs/rl.yaml says each). info: task, instruction, phase, progress (the
dataset's label of the state), events of the step, success / is_success, collision, dropped,
holding (the label's grasp: gripped, off the table, moving with the hand), container_position (with
rl.privileged), action_clipped, score (the scorer's, when the step asked it) and step.

step() after the episode ended raises densereward.RunError; so does a scorer that fails, with its
message, and the env is usable again after reset(). An engine that gives up mid-step (an unstable
state) ends the episode instead: truncated, reward 0, the last good observation, and its reason in
info["physics_fault"].
"""
try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:
    raise ImportError(f"densereward.Env needs gymnasium ({e}); install it with: pip install 'densereward[gym]'") from e
import numpy as np

from . import default_config
from ._densereward import RlEnv


class Env(gymnasium.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, config=None, overrides=(), plugin_paths=(), render_mode=None, goal=None, reward=None):
        """`overrides`: --set-style "KEY=VALUE" texts (rl.*, physics.*, scorer.* ...); `goal` and
        `reward` are shorthands for rl.goal and rl.reward."""
        overrides = list(overrides)
        if goal is not None:
            overrides.insert(0, f"rl.goal={goal}")
        if reward is not None:
            overrides.insert(0, f"rl.reward={reward}")
        self._core = RlEnv(config or default_config(), overrides, [str(p) for p in plugin_paths])
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: this env renders 'rgb_array' only")
        if render_mode == "rgb_array" and not self._core.cameras:
            raise ValueError("render_mode 'rgb_array' shows the first camera of rl.cameras, and it names none")
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=self._core.control_hz)
        dof = self._core.arm_dof
        f32 = np.float32
        obs = {
            "joint_state": spaces.Box(-np.inf, np.inf, (2 * dof + 1,), f32),
            "ee_pose": spaces.Box(-np.inf, np.inf, (7,), f32),
        }
        if self._core.privileged:
            obs["object_pose"] = spaces.Box(-np.inf, np.inf, (7,), f32)
        size = self._core.image_size
        for cam in self._core.cameras:
            obs[cam] = spaces.Box(0, 255, (size, size, 3), np.uint8)
        self.observation_space = spaces.Dict(obs)
        self.action_space = spaces.Box(-1.0, 1.0, (4,), f32)
        self._last = None

    @property
    def max_steps(self):
        return self._core.max_steps

    def reset(self, *, seed=None, options=None):
        """The scene of `seed` (with no seed, one drawn from the env's generator); a seed is a whole
        number in [0, 2**64), checked before anything is reseeded."""
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))
                                 or not 0 <= int(seed) < 2**64):
            raise ValueError(f"reset(seed={seed!r}): a seed is a whole number in [0, 2**64)")
        super().reset(seed=seed)
        scene_seed = seed if seed is not None else int(self.np_random.integers(0, 2**53))
        obs, info = self._core.reset(int(scene_seed))
        info["scene_seed"] = int(scene_seed)
        self._last = obs
        return obs, info

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        obs, reward, terminated, truncated, info = self._core.step(a.tolist())
        self._last = obs
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self):
        if self.render_mode != "rgb_array" or self._last is None:
            return None
        return self._last[self._core.cameras[0]]
