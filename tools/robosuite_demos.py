#!/usr/bin/env python3
"""Records robosuite demonstrations the way robosuite users record them, from a scripted policy
instead of a teleoperator: robosuite's own DataCollectionWrapper and gather_demonstrations_as_hdf5
(robosuite/scripts/collect_human_demonstrations.py) write the demo.hdf5 that LIBERO, MimicGen and
RoboCasa files share (data/demo_N with states, actions and the model_file MJCF).

For each demonstration the script also keeps what robosuite itself computed on every recorded
state, the reference `densereward label` is checked against (tests/integration/import/):
  reference.hdf5: demo_N/{eef_pos, eef_quat, finger_pos (T x 2 x 3), object_pos, object_quat,
  success (robosuite's _check_success), finger_contact (a finger geom touching the object),
  object_on_table (the object touching the table)}.

  python robosuite_demos.py --env Lift --demos 20 --seed 1 --out DIR
Needs robosuite (1.5.2) and its MuJoCo (3.x) in the interpreter that runs it, e.g. the venv of
tests/python/robosuite_requirements.txt (scripts/python_env.sh robosuite).
"""
import argparse
import json
import os
import shutil
import sys
import tempfile

import h5py
import numpy as np


def scripted_policy(env, obs, object_key, target, rng):
    """A generator of OSC_POSE delta actions: above the object, down, close, lift (and, with a
    target, carry there, lower and open)."""
    def toward(goal, grip, tol=0.01, steps=200, gain=12.0):
        nonlocal obs
        for _ in range(steps):
            delta = goal - obs["robot0_eef_pos"]
            if np.linalg.norm(delta) < tol:
                return
            action = np.zeros(7)
            action[:3] = np.clip(gain * delta, -1, 1)
            action[6] = grip
            obs = yield action
    def hold(grip, steps):
        nonlocal obs
        for _ in range(steps):
            action = np.zeros(7)
            action[6] = grip
            obs = yield action

    jitter = rng.uniform(-0.004, 0.004, size=2)
    start = obs[object_key + "_pos"].copy()
    above = start + np.array([jitter[0], jitter[1], 0.10])
    yield from toward(above, -1)
    grasp = obs[object_key + "_pos"] + np.array([jitter[0], jitter[1], 0.0])
    yield from toward(grasp, -1, tol=0.006)
    yield from hold(1, 15)
    yield from toward(grasp + np.array([0, 0, 0.15]), 1, tol=0.01)
    if target is not None:
        yield from toward(np.array([target[0], target[1], obs["robot0_eef_pos"][2]]), 1, tol=0.01, steps=300)
        yield from toward(np.array([target[0], target[1], target[2] + 0.12]), 1, tol=0.01)
        yield from hold(-1, 15)
    yield from hold(-1 if target is not None else 1, 10)


def reference(env, object_body, object_geoms, support_body):
    """What robosuite's MuJoCo computes from the state the simulation is in: the state (time, qpos,
    qvel) copied into fresh data and forwarded, as robosuite's own set_state_from_flattened and
    forward do (the data after a step holds the kinematics of the step's start)."""
    import mujoco
    model = env.sim.model._model
    data = mujoco.MjData(model)
    data.time = env.sim.data.time
    data.qpos[:] = env.sim.data.qpos
    data.qvel[:] = env.sim.data.qvel
    mujoco.mj_forward(model, data)
    name = lambda kind, n: mujoco.mj_name2id(model, kind, n)
    robot = env.robots[0]
    eef = name(mujoco.mjtObj.mjOBJ_SITE, "gripper0_right_grip_site")
    body = name(mujoco.mjtObj.mjOBJ_BODY, object_body)
    fingers = [name(mujoco.mjtObj.mjOBJ_BODY, n) for n in ("gripper0_right_leftfinger", "gripper0_right_rightfinger")]
    important = robot.gripper["right"].important_geoms if isinstance(robot.gripper, dict) else robot.gripper.important_geoms
    finger_geoms = {name(mujoco.mjtObj.mjOBJ_GEOM, g) for g in important["left_finger"] + important["right_finger"]}
    object_ids = {name(mujoco.mjtObj.mjOBJ_GEOM, g) for g in object_geoms}
    support = name(mujoco.mjtObj.mjOBJ_BODY, support_body)
    table = {g for g in range(model.ngeom) if model.geom_bodyid[g] == support}
    pairs = [(data.contact[i].geom1, data.contact[i].geom2) for i in range(data.ncon)]
    touch = lambda a, b: any((g1 in a and g2 in b) or (g2 in a and g1 in b) for g1, g2 in pairs)
    eef_quat = np.zeros(4)
    mujoco.mju_mat2Quat(eef_quat, np.array(data.site_xmat[eef]))
    return {
        "eef_pos": np.array(data.site_xpos[eef]),
        "eef_quat": eef_quat,
        "finger_pos": np.array([data.xpos[f] for f in fingers]),
        "object_pos": np.array(data.xpos[body]),
        "object_quat": np.array(data.xquat[body]),
        "success": bool(env._check_success()),
        "finger_contact": touch(finger_geoms, object_ids),
        "object_on_table": touch(table, object_ids),  # the body it rests on: Lift's table, PickPlaceCan's bin1
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="Lift", choices=["Lift", "PickPlaceCan"])
    parser.add_argument("--demos", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", required=True)
    parser.add_argument("--max-attempts", type=int, default=0, help="default: 3 x demos")
    args = parser.parse_args()

    import robosuite as suite
    from robosuite.controllers import load_composite_controller_config
    from robosuite.scripts.collect_human_demonstrations import gather_demonstrations_as_hdf5
    from robosuite.wrappers import DataCollectionWrapper

    config = load_composite_controller_config(controller="BASIC", robot="Panda")
    env = suite.make(args.env, robots="Panda", controller_configs=config, has_renderer=False,
                     has_offscreen_renderer=False, use_camera_obs=False, use_object_obs=True,
                     ignore_done=True, control_freq=20, seed=args.seed)
    env_info = json.dumps({"env_name": args.env, "robots": ["Panda"], "controller_configs": config})
    raw = tempfile.mkdtemp(prefix="robosuite_raw_")
    collector = DataCollectionWrapper(env, raw)
    rng = np.random.default_rng(args.seed)
    if args.env == "Lift":
        object_key, object_body, support_body, target = "cube", "cube_main", "table", None
    else:
        object_key, object_body, support_body = "Can", "Can_main", "bin1"
    os.makedirs(args.out, exist_ok=True)
    references = {}  # episode folder -> robosuite's own view of each recorded state
    failed = []
    made, attempts = 0, 0
    while made < args.demos and attempts < (args.max_attempts or 3 * args.demos):
        attempts += 1
        obs = collector.reset()
        if args.env == "PickPlaceCan":
            target = env.target_bin_placements[env.object_to_id["can"]]
        object_geoms = [g for g in env.sim.model.geom_names if g and g.startswith(object_body.split("_")[0] + "_g")]
        # The wrapper records the state before the first action and after every action; gather
        # drops the last, so states[i] is the state action i was taken in.
        states = [reference(env, object_body, object_geoms, support_body)]
        policy = scripted_policy(env, obs, object_key, target, rng)
        action = next(policy)
        while True:
            obs, _, _, _ = collector.step(action)
            states.append(reference(env, object_body, object_geoms, support_body))
            try:
                action = policy.send(obs)
            except StopIteration:
                break
        success = env._check_success()
        print(f"attempt {attempts}: {len(states) - 1} steps, success {success}", file=sys.stderr)
        if success:
            made += 1
            references[os.path.basename(collector.ep_directory)] = states[:-1]
        else:
            failed.append(collector.ep_directory)
    collector.close()
    # An attempt that did not end in success goes, so that gather keeps none of it (the wrapper
    # writes into its folder until the next reset, so it goes only now).
    for folder in failed:
        shutil.rmtree(folder, ignore_errors=True)
    # gather_demonstrations_as_hdf5 numbers the folders it keeps in os.listdir order.
    order = [d for d in os.listdir(raw) if d in references]
    gather_demonstrations_as_hdf5(raw, args.out, env_info)
    shutil.rmtree(raw, ignore_errors=True)
    with h5py.File(os.path.join(args.out, "demo.hdf5"), "r") as f, \
            h5py.File(os.path.join(args.out, "reference.hdf5"), "w") as out:
        for k, folder in enumerate(order):
            name = f"demo_{k + 1}"
            states = references[folder]
            assert f["data"][name]["states"].shape[0] == len(states), (name, folder)
            group = out.create_group(name)
            for key in states[0]:
                group.create_dataset(key, data=np.array([s[key] for s in states]))
    print(f"{made} demonstrations of {args.env} in {attempts} attempts: {args.out}/demo.hdf5")
    return 0 if made == args.demos else 1


if __name__ == "__main__":
    sys.exit(main())
