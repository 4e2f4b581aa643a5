"""densereward's Python bindings and its Gymnasium environment, in the test virtual environment.

Usage: rl_env_test.py SOURCE_DIR WORK_DIR DENSEREWARD_CLI   (PYTHONPATH holds <build>/python)
"""
import http.server
import json
import os
import subprocess
import sys
import threading
import unittest

import gymnasium
import numpy as np

import densereward

SRC, WORK, CLI = sys.argv[1], sys.argv[2], sys.argv[3]
CONFIG = os.path.join(SRC, "configs", "rl.yaml")
# One object keeps the scripted grasp simple; the scene still differs by seed.
CAN = ["rl.tasks=[can]"]


DATASET = os.path.join(WORK, "ds")
MODEL = os.path.join(WORK, "model.onnx")


def setUpModule():
    """A two-episode dataset at 32 px, and a learned model trained on it for a few steps, as ONNX."""
    size = [f"cameras.{c}.{k}=32" for c in (0, 1) for k in ("width", "height")]
    def cli(*args):
        subprocess.run([CLI, *args], check=True, capture_output=True)
    cli("generate", os.path.join(SRC, "configs", "default.yaml"), "--episodes", "2", "--no-previews", "--seed", "3",
        "--out", DATASET, *[x for o in size for x in ("--set", o)])
    cli("train", DATASET, "--out", os.path.join(WORK, "model.pt"), "--split", "all", "--epochs", "1", "--camera",
        "exterior", "--set", "trainer.arch=v1", "--set", "trainer.size=32", "--set", "trainer.epoch_samples=64")
    cli("export", "onnx", os.path.join(WORK, "model.pt"), "--out", MODEL)


def make(*overrides, **kwargs):
    return densereward.Env(CONFIG, overrides=CAN + list(overrides), **kwargs)


def scripted(obs, stage):
    """The package's scripted pick-and-lift (densereward.lift_expert)."""
    return densereward.lift_expert(obs, stage).astype(np.float32)


def hovering(obs, stage):
    """The scripted grasp that stops 3 cm up, 2 cm short of the lift goal, and stays there."""
    stage.setdefault("rest", float(obs["object_pose"][2]))
    action = scripted(obs, stage)
    if stage["name"] == "up" and obs["object_pose"][2] > stage["rest"] + 0.03:
        action[:3] = 0.0
    return action


def run_scripted(env, seed, steps=100, policy=scripted):
    obs, info = env.reset(seed=seed)
    stage, out = {}, [(None, info)]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(policy(obs, stage))
        out.append((r, info))
        if term or trunc:
            break
    return out


class Bindings(unittest.TestCase):
    def test_config_is_checked_and_names_a_bad_key(self):
        cfg = densereward.Config(CONFIG, overrides=["rl.max_steps=50"])
        self.assertIn("max_steps: 50", cfg.effective_yaml)
        with self.assertRaises(densereward.ConfigError) as e:
            densereward.Config(CONFIG, overrides=["rl.no_such_key=1"])
        self.assertIn("no_such_key", str(e.exception))
        with self.assertRaises(densereward.ConfigError) as e:  # a reward outside the choices, named with its key
            densereward.Env(CONFIG, overrides=["rl.reward=lingering"])
        self.assertIn("rl.reward", str(e.exception))
        self.assertIn("lingering", str(e.exception))
        with self.assertRaises(ValueError):  # ConfigError is a ValueError
            densereward.Config(os.path.join(WORK, "missing.yaml"))
        # A task the library lacks is refused when the env is made, naming rl.tasks (not at reset()).
        with self.assertRaises(densereward.ConfigError) as e:
            densereward.Env(CONFIG, overrides=["rl.tasks=[unicorn]"])
        self.assertIn("rl.tasks", str(e.exception))
        self.assertIn("unicorn", str(e.exception))

    def test_a_seed_out_of_range_is_refused_before_anything_is_reseeded(self):
        env = make()
        env.reset(seed=3)
        state = env.np_random.bit_generator.state
        for bad in (2**70, -1, 1.5, True, "7"):
            with self.assertRaises(ValueError) as e:
                env.reset(seed=bad)
            self.assertIn("[0, 2**64)", str(e.exception))
        self.assertEqual(env.np_random.bit_generator.state, state, "a refused seed reseeded the env")
        env.reset(seed=2**64 - 1)
        env.close()

    def test_dataset_episodes_are_numpy_and_scorers_score_them(self):
        data = densereward.Dataset(DATASET)
        self.assertEqual(len(data), 2)
        ep = data[0]
        self.assertEqual(ep["rewards"].shape, (ep["frames"],))
        self.assertEqual(ep["ee_positions"].shape, (ep["frames"], 3))
        frames = data.images(0, ep["cameras"][0])
        self.assertEqual(frames.shape, (ep["frames"], 32, 32, 3))
        self.assertEqual(frames.dtype, np.uint8)
        with self.assertRaises(IndexError):
            data[2]
        # The cameras as they drew the episode: the exterior camera stands still and projects the
        # hand's position inside its image; the wrist camera rides on the hand.
        cam = data.camera(0, "exterior")
        self.assertEqual(cam["intrinsics"].shape, (3, 3))
        self.assertEqual(cam["extrinsics"].shape, (ep["frames"], 4, 4))
        self.assertEqual((cam["width"], cam["height"]), (32, 32))
        np.testing.assert_array_equal(cam["extrinsics"][0], cam["extrinsics"][-1])
        hand = np.append(ep["ee_positions"][0], 1.0)
        x, y, z = (np.linalg.inv(cam["extrinsics"][0]) @ hand)[:3]
        u, v, _ = cam["intrinsics"] @ np.array([x / z, y / z, 1.0])
        self.assertTrue(z > 0 and 0 <= u < 32 and 0 <= v < 32, (u, v, z))
        wrist = data.camera(0, "wrist")["extrinsics"]
        self.assertGreater(np.abs(wrist[0] - wrist[-1]).max(), 0.01)
        self.assertIn('"lights"', ep["appearance"])
        with self.assertRaises(densereward.RunError):
            data.camera(0, "no_such_camera")
        oracle = densereward.Scorer("oracle")
        t = ep["frames"] // 2
        self.assertAlmostEqual(oracle.score(ep["instruction"], frames[t], privileged={"reward_label": float(ep["rewards"][t])}),
                               float(ep["rewards"][t]), places=6)
        with self.assertRaises(densereward.RunError) as e:  # the oracle needs privileged data
            oracle.score(ep["instruction"], frames[t])
        self.assertIn("privileged", str(e.exception))
        model = densereward.Scorer("onnx", overrides=[f"scorer.model={MODEL}"])
        history = [frames[t - k] for k in range(model.history_length, 0, -1)]
        flipped = frames[t][:, ::-1]  # a view with a negative stride: converted, kept alive while scored
        a = model.score(ep["instruction"], flipped, history=history)
        self.assertEqual(a, model.score(ep["instruction"], np.ascontiguousarray(flipped), history=history))
        self.assertTrue(0 <= a <= 1)
        with self.assertRaises(ValueError):
            model.score(ep["instruction"], frames[t][:, :, 0], history=history)
        linear = densereward.Scorer("time_linear")
        self.assertAlmostEqual(linear.score("", frames[t], frame_index=5, episode_length=11), 0.5, places=6)


class Environment(unittest.TestCase):
    def test_check_env_passes_with_and_without_images(self):
        from gymnasium.utils.env_checker import check_env
        check_env(make(), skip_render_check=True)
        env = make("rl.cameras=[exterior]", "rl.image_size=32", render_mode="rgb_array")
        check_env(env, skip_render_check=False)
        obs, _ = env.reset(seed=4)
        self.assertEqual(obs["exterior"].shape, (32, 32, 3))
        self.assertEqual(env.render().shape, (32, 32, 3))

    def test_registered_ids_make_envs(self):
        env = gymnasium.make("densereward/PickLift-v0", overrides=CAN + ["rl.max_steps=3"])
        env.reset(seed=1)
        for _ in range(3):
            _, _, term, trunc, _ = env.step(env.action_space.sample())
        self.assertTrue(trunc or term)

    def test_vectorised_async_env_of_two(self):
        venv = gymnasium.vector.AsyncVectorEnv([lambda: make("rl.max_steps=5") for _ in range(2)])
        try:
            obs, _ = venv.reset(seed=[11, 12])
            self.assertEqual(obs["joint_state"].shape[0], 2)
            self.assertFalse(np.array_equal(obs["object_pose"][0], obs["object_pose"][1]))  # two scenes
            for _ in range(7):  # past the truncation: the vector env resets its envs itself
                obs, rew, term, trunc, _ = venv.step(venv.action_space.sample())
            self.assertEqual(rew.shape, (2,))
        finally:
            venv.close()

    def test_same_seed_and_actions_give_the_same_trajectory(self):
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1, 1, (25, 4)).astype(np.float32)
        runs = []
        for _ in range(2):
            env = make()
            obs, _ = env.reset(seed=21)
            traj = [obs]
            for a in actions:
                traj.append(env.step(a)[0])
            runs.append(traj)
        for a, b in zip(*runs):
            for key in a:
                np.testing.assert_array_equal(a[key], b[key])
        other = make()
        obs, _ = other.reset(seed=22)
        self.assertFalse(np.array_equal(obs["object_pose"], runs[0][0]["object_pose"]))


class Rewards(unittest.TestCase):
    """Each reward on the scripted grasp of one scene."""
    SEED = 5

    def test_sparse_is_one_on_the_success_step_and_ends_the_episode(self):
        steps = run_scripted(make(), self.SEED)
        rewards = [r for r, _ in steps[1:]]
        self.assertTrue(steps[-1][1]["success"], "the scripted grasp lifts the can")
        self.assertEqual(rewards[-1], 1.0)
        self.assertEqual(sum(rewards[:-1]), 0.0)
        events = [e for _, info in steps for e, _ in info["events"]]
        self.assertIn("lift_off", events)

    def test_the_scripted_grasp_lifts_on_every_physics_backend(self):
        for physics in ("bullet", "simbody"):
            with self.subTest(physics=physics):
                steps = run_scripted(make(f"physics.plugin={physics}"), self.SEED)
                self.assertTrue(steps[-1][1]["success"])
                self.assertEqual(steps[-1][0], 1.0)
                self.assertEqual(steps[-1][1]["phase"], "lift")

    def test_an_open_gripper_shoving_the_can_onto_the_plate_earns_at_most_the_touch_share(self):
        """The shortcut an optimiser finds: the fingers open, the hand comes down on the can and
        shoves it over onto the plate (scene 7 on MuJoCo). The label pays reaching and touching,
        never Lift, Move or Place; the oracle's dense reward is that label."""
        touch_share = 0.25  # densereward/label.h: ProgressWeights::touch_share()
        env = densereward.Env(CONFIG, overrides=CAN + ["rl.max_steps=200", "rl.reward=dense"])
        obs, _ = env.reset(seed=7)
        obs, _, _, _, info = env.step([0, 0, 0, -1])
        plate = info["container_position"].astype(float)
        stage, progress = "above", []
        for _ in range(199):
            ee, obj = obs["ee_pose"][:3].astype(float), obs["object_pose"][:3].astype(float)
            if stage == "above":
                target = obj + [0, 0, 0.14]
                stage = "down" if np.linalg.norm(target - ee) < 0.01 else stage
            elif stage == "down":  # open, down over the can to 4 cm above the table
                target = np.append(obj[:2], 0.04)
                stage = "sweep" if np.linalg.norm(target - ee) < 0.01 else stage
            else:
                target = np.append(plate[:2], 0.04)
            obs, r, term, trunc, info = env.step(np.append(np.clip((target - ee) / 0.02, -1, 1), -1.0))
            progress.append(info["progress"])
            self.assertAlmostEqual(r, info["progress"], places=9)
            self.assertFalse(info["holding"])
            self.assertIn(info["phase"], ("reach", "grasp"))
            if np.linalg.norm(plate[:2] - obs["object_pose"][:2]) < 0.03 or term or trunc:
                break
        self.assertLess(np.linalg.norm(plate[:2] - obs["object_pose"][:2]), 0.03, "the can lies on the plate")
        self.assertEqual(info["phase"], "grasp")  # it touched the can
        self.assertLessEqual(max(progress), touch_share + 1e-9)

    def test_dense_oracle_rises_through_the_grasp(self):
        steps = run_scripted(make("rl.reward=dense"), self.SEED)
        rewards = np.array([r for r, _ in steps[1:]])
        progress = np.array([info["progress"] for _, info in steps[1:]])
        np.testing.assert_allclose(rewards, progress, atol=1e-9)  # the oracle is the label
        self.assertGreater(rewards[-1], 0.3)  # into Lift (the progress of Lift starts at 0.3)
        self.assertGreater(rewards[-1], rewards[0] + 0.2)
        phases = [info["phase"] for _, info in steps[1:]]
        self.assertEqual(phases[-1], "lift")
        self.assertIn("grasp", phases)

    def test_ppo_scores_on_chunk_ends_and_adds_the_sparse_reward(self):
        steps = run_scripted(make("rl.reward=ppo", "rl.chunk=5"), self.SEED)
        beta = 5 / 100
        last = len(steps) - 2
        for t, (r, info) in enumerate(steps[1:]):
            ends = (t + 1) % 5 == 0 or t == last
            self.assertEqual(info["score"] is not None, ends, f"step {t}")
            sparse = 1.0 if t == last else 0.0
            expected = sparse + (beta * info["score"] if ends else 0.0)
            self.assertAlmostEqual(r, expected, places=9, msg=f"step {t}")

    def test_shaped_is_sparse_plus_a_telescoping_potential_difference(self):
        """r_t = sparse + lambda (gamma Phi_{t+1} - Phi_t), Phi the oracle's score, 0 after the success:
        the discounted shaping terms sum to lambda (gamma^T Phi_T - Phi_0) on the recorded episode."""
        lam, gamma = 0.5, 0.95
        for steps, ends_in_success in ((100, True), (20, False)):
            with self.subTest(steps=steps):
                env = make("rl.reward=shaped", f"rl.shaping_lambda={lam}", f"rl.gamma={gamma}", f"rl.max_steps={steps}")
                run = run_scripted(env, self.SEED)
                phi = [run[0][1]["score"]] + [info["score"] for _, info in run[1:]]
                self.assertEqual(run[-1][1]["success"], ends_in_success)
                shaping = [r - (1.0 if info["success"] else 0.0) for r, info in run[1:]]
                T = len(shaping)
                discounted = sum(gamma ** t * x for t, x in enumerate(shaping))
                last = 0.0 if ends_in_success else phi[-1]
                self.assertAlmostEqual(discounted, lam * (gamma ** T * last - phi[0]), places=9)
                for t, (r, info) in enumerate(run[1:]):
                    self.assertAlmostEqual(info["score"], info["progress"], places=9)  # the oracle's Phi is the label

    def test_succeeding_is_worth_at_least_hovering_for_the_rewards_that_keep_the_optimum(self):
        """Two fixed trajectories in the real environment: the scripted grasp that lifts the can to the
        goal (the episode ends), and the same grasp hovering 2 cm short of the goal until max_steps.
        Discounted at 0.99: sparse, dsrl and shaped pay succeeding at least as much; shaped more;
        dense pays hovering more (why `config check` warns about it)."""
        gamma = 0.99
        def ret(reward, policy):
            run = run_scripted(make(f"rl.reward={reward}", f"rl.gamma={gamma}"), self.SEED, policy=policy)
            return sum(gamma ** t * r for t, (r, _) in enumerate(run[1:])), run[-1][1]
        for reward in ("sparse", "dsrl", "shaped", "dense"):
            with self.subTest(reward=reward):
                succeed, end_s = ret(reward, scripted)
                hover, end_h = ret(reward, hovering)
                self.assertTrue(end_s["success"])
                self.assertFalse(end_h["success"])
                self.assertEqual(end_h["phase"], "lift")  # held, 3 cm up: short of the goal
                self.assertEqual(end_h["step"], 100)
                if reward == "dense":
                    self.assertGreater(hover, succeed)
                else:
                    self.assertGreaterEqual(succeed, hover)
                if reward == "shaped":
                    self.assertGreater(succeed, hover + 0.1)

    def test_dense_forms_can_score_every_c_steps(self):
        """rl.score_every = 5: the scorer is asked at reset, on every fifth step and on the last; the
        reward holds the last score between."""
        for reward in ("dense", "dsrl", "shaped"):
            with self.subTest(reward=reward):
                run = run_scripted(make(f"rl.reward={reward}", "rl.score_every=5"), self.SEED)
                self.assertIsNotNone(run[0][1]["score"])
                held = run[0][1]["score"]
                last = len(run) - 2
                for t, (r, info) in enumerate(run[1:]):
                    self.assertEqual(info["score"] is not None, (t + 1) % 5 == 0 or t == last, f"step {t}")
                    previous, held = held, (info["score"] if info["score"] is not None else held)
                    if reward == "dense":
                        self.assertAlmostEqual(r, held, places=9)
                    elif reward == "dsrl" and t != last:
                        self.assertAlmostEqual(r, -1.0 + held, places=9)
                    elif reward == "shaped":
                        sparse = 1.0 if info["success"] else 0.0
                        nxt = 0.0 if info["success"] else held
                        self.assertAlmostEqual(r, sparse + 0.99 * nxt - previous, places=9)

    def test_a_learned_model_scores_the_frames_of_its_camera(self):
        """The learned model (its ONNX export: this process holds PyTorch) sees the exterior camera at
        its 32 px; an observation camera of the same name and size is the same render."""
        learned = ["rl.reward=dense", "rl.scorer=onnx", f"scorer.model={MODEL}"]
        alone = run_scripted(make(*learned), self.SEED)
        shared = run_scripted(make(*learned, "rl.cameras=[exterior]", "rl.image_size=32"), self.SEED)
        a, b = [r for r, _ in alone[1:]], [r for r, _ in shared[1:]]
        self.assertEqual(a, b)
        self.assertTrue(all(0 <= r <= 1 for r in a))
        self.assertGreater(len(set(a)), 1)  # the score follows the frames

    def test_dsrl_is_minus_one_plus_score_and_the_final_success_the_score(self):
        steps = run_scripted(make("rl.reward=dsrl"), self.SEED)
        for r, info in steps[1:-1]:
            self.assertAlmostEqual(r, -1.0 + info["score"], places=9)
        r, info = steps[-1]
        self.assertTrue(info["success"])
        self.assertAlmostEqual(r, info["score"], places=9)


class BadInput(unittest.TestCase):
    def test_actions_outside_the_bounds_are_clipped_or_refused(self):
        env = make()
        env.reset(seed=1)
        _, _, _, _, info = env.step([3.0, 0, 0, 0])
        self.assertTrue(info["action_clipped"])
        with self.assertRaises(ValueError) as e:
            env.step([np.nan, 0, 0, 0])
        self.assertIn("not finite", str(e.exception))
        with self.assertRaises(ValueError):
            env.step([0, 0, 0])
        strict = make("rl.out_of_bounds=error")
        strict.reset(seed=1)
        with self.assertRaises(ValueError) as e:
            strict.step([0, 1.5, 0, 0])
        self.assertIn("outside [-1, 1]", str(e.exception))
        strict.step([0, 0.5, 0, 0])  # the episode goes on

    def test_step_after_the_end_is_an_error_until_reset(self):
        env = make("rl.max_steps=2")
        env.reset(seed=1)
        env.step([0, 0, 0, 0])
        _, _, _, trunc, _ = env.step([0, 0, 0, 0])
        self.assertTrue(trunc)
        with self.assertRaises(densereward.RunError) as e:
            env.step([0, 0, 0, 0])
        self.assertIn("reset()", str(e.exception))
        env.reset(seed=1)
        env.step([0, 0, 0, 0])

    def test_an_engine_that_gives_up_truncates_the_episode(self):
        """MuJoCo at 20 ms steps under 0.2 m random jumps becomes unstable now and then: the step is
        truncated with reward 0, the last good observation and the reason; then reset works."""
        env = make("physics.timestep=0.02", "physics.control_hz=50", "rl.max_translation=0.2", "rl.max_steps=300",
                   "rl.reward=dense")
        rng = np.random.default_rng(0)
        info = {}
        for seed in range(1, 12):
            obs, _ = env.reset(seed=seed)
            for _ in range(300):
                prev = obs
                obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 4))
                if term or trunc:
                    break
            if "physics_fault" in info:
                break
        self.assertIn("unstable", info.get("physics_fault", "no fault in 11 episodes"))
        self.assertTrue(trunc)
        self.assertEqual(r, 0.0)
        for key in obs:
            np.testing.assert_array_equal(obs[key], prev[key])
        with self.assertRaises(densereward.RunError):
            env.step([0, 0, 0, 0])
        env.reset(seed=1)
        self.assertNotIn("physics_fault", env.step([0, 0, 0, 0])[4])

    def test_a_scorer_failing_mid_episode_surfaces_and_reset_recovers(self):
        answered = {"n": 0}

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_POST(self):
                self.rfile.read(int(self.headers["Content-Length"]))
                answered["n"] += 1
                if answered["n"] in (3, 4):  # the third and fourth requests fail
                    self.send_response(500)
                    self.end_headers()
                    self.wfile.write(b"model crashed")
                    return
                body = json.dumps({"choices": [{"message": {"content": "0.25"}}]}).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *args):
                pass

        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        try:
            url = f"http://127.0.0.1:{server.server_address[1]}"
            env = make("rl.reward=dense", "rl.scorer=openai_vlm", f"scorer.url={url}", "scorer.retries=0",
                       "cameras.0.width=32", "cameras.0.height=32")
            env.reset(seed=2)
            self.assertEqual(env.step([0, 0, 0, 0])[1], 0.25)
            self.assertEqual(env.step([0, 0, 0, 0])[1], 0.25)
            with self.assertRaises(densereward.RunError) as e:
                env.step([0, 0, 0, 0])
            self.assertIn("openai_vlm", str(e.exception))
            self.assertIn("500", str(e.exception))
            with self.assertRaises(densereward.RunError):  # the episode is over
                env.step([0, 0, 0, 0])
            env.reset(seed=2)
            with self.assertRaises(densereward.RunError):  # the fourth request fails too
                env.step([0, 0, 0, 0])
            env.reset(seed=2)
            self.assertEqual(env.step([0, 0, 0, 0])[1], 0.25)
        finally:
            server.shutdown()


class Training(unittest.TestCase):
    def test_a_short_ppo_run_completes(self):
        from gymnasium.wrappers import FlattenObservation
        from stable_baselines3 import PPO
        env = FlattenObservation(make("rl.reward=dense", "rl.max_steps=50"))
        model = PPO("MlpPolicy", env, n_steps=512, batch_size=128, n_epochs=2, seed=0, device="cpu", verbose=0)
        model.learn(total_timesteps=2048)
        obs, _ = env.reset(seed=3)
        action, _ = model.predict(obs, deterministic=True)
        self.assertEqual(action.shape, (4,))
        self.assertTrue(np.all(np.abs(action) <= 1))


class Finetune(unittest.TestCase):
    """experiments/rl_finetune/finetune.py end to end on a tiny budget, and its base policy."""

    @classmethod
    def setUpClass(cls):
        cls.out = os.path.join(WORK, "finetune")
        cls.script = os.path.join(SRC, "experiments", "rl_finetune", "finetune.py")
        run = subprocess.run([sys.executable, cls.script, "--out", cls.out, "--demos", "2", "--seeds", "0",
                              "--steps", "400", "--eval-every", "200", "--eval-scenes", "2", "--n-steps", "200",
                              "--batch-size", "100", "--bc-iterations", "200", "--workers", "1", "--max-steps", "60",
                              "--model", MODEL, "--model-dataset", DATASET],
                             capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
        cls.result = run

    def test_every_row_runs_and_reports_its_curve(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr[-3000:])
        with open(os.path.join(self.out, "results.json")) as f:
            results = json.load(f)
        self.assertEqual(sorted(results["rows"]), sorted(["sparse", "shaped_learned", "shaped_oracle", "ppo_learned"]))
        self.assertEqual(results["args"]["config"], os.path.join("configs", "rl.yaml"))  # no machine's folders
        for row, r in results["rows"].items():
            self.assertEqual(r["steps"], [0, 200, 400], row)
            self.assertTrue(all(0 <= x <= 1 for x in r["success_mean"]), row)
        with open(os.path.join(self.out, "results.md")) as f:
            self.assertIn("| shaped_oracle | 1 |", f.read())
        self.assertGreater(os.path.getsize(os.path.join(self.out, "curves.png")), 1000)
        self.assertIn("disjoint", self.result.stdout)

    def test_the_base_policy_saves_loads_acts_and_refuses_another_env(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr[-3000:])
        sys.path.insert(0, os.path.dirname(self.script))
        import finetune
        policy = finetune.BcPolicy.load(os.path.join(self.out, "bc.pt"), env=make())
        env = make()
        obs, _ = env.reset(seed=3)
        for _ in range(5):
            action = policy.act(obs)
            self.assertEqual(action.shape, (4,))
            self.assertTrue(np.all(np.abs(action) <= 1))
            obs, *_ = env.step(action)
        self.assertEqual(policy.act(obs).tolist(), policy.act(obs).tolist())  # deterministic
        with self.assertRaises(ValueError) as e:  # no object pose in the observation: 7 values fewer
            finetune.BcPolicy.load(os.path.join(self.out, "bc.pt"), env=make("rl.privileged=false"))
        self.assertIn("observation values", str(e.exception))

    def test_scenes_shared_with_the_reward_models_training_are_refused(self):
        sys.path.insert(0, os.path.dirname(self.script))
        import finetune
        trained_on = finetune.model_training_scenes(DATASET)
        self.assertEqual(len(trained_on), 2)
        sets = {"test": set(finetune.scene_seeds("test", 5)), "reward model's training": trained_on}
        finetune.refuse_shared(sets)  # disjoint: fine
        sets["test"].add(next(iter(trained_on)))
        with self.assertRaises(SystemExit) as e:
            finetune.refuse_shared(sets)
        self.assertIn("the test and reward model's training scenes share 1 seeds", str(e.exception))


if __name__ == "__main__":
    os.makedirs(WORK, exist_ok=True)
    unittest.main(argv=[sys.argv[0], "-v"])
