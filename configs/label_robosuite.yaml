# `densereward label DEMOS.hdf5 --out DIR` reads the cameras, the renderer and the tracker's episode
# thresholds from here; the robot, the object and the scene come from each demonstration's own model
# (robosuite's names: --object, --container, --table, --robot-root, --ee-link name others).
# The cameras are placed for robosuite's table-top tasks (the table's top at z = 0.8 m, the arm's
# base at x = -0.56 m; PickPlace's bins at y = -0.25 and 0.28 m, both in the exterior view); the wrist camera rides on robosuite's Panda hand. This is not a generation
# config: its wrist camera names a link of the demos' robot, which `config check` (checking a
# generation's robot: section) does not know.
schema_version: 1
renderer: { plugin: mujoco_gl, shadows: false, reflections: false, multisample: 0 }
cameras:
  - { name: exterior, width: 224, height: 224, fovy: 60, position: [1.0, 0.0, 1.5], target: [0.0, 0.0, 0.84] }
  - { name: wrist, width: 224, height: 224, fovy: 75, mount: gripper0_right_right_gripper,
      position: [0.0, 0.055, 0.04], target: [0.0, 0.01, 0.2], up: [0, 1, 0] }
# transport_clearance: the object's bottom 5 cm above the bin's walls while it is carried (a branch's
# Transport; 10 cm puts PickPlaceCan's target bin out of the Panda's reach).
episode: { frame_hz: 20, d_place: 0.06, transport_clearance: 0.05 }
# `--branch MODES`: each demo branched from one of its frames into simulated failures of its scene,
# on this engine and planner (the grasp is the demo's own; see docs/generating-data.md, "Branches").
physics: { plugin: mujoco, timestep: 0.002, control_hz: 100 }
planner: { plugin: ompl, algorithm: RRTConnect, max_checks: 30000 }
modes:
  - { plugin: miss }
  - { plugin: collision }
  - { plugin: smooth }
  - { plugin: fall }
  - { plugin: recover }
  - { plugin: success }
