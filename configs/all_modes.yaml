# All six failure modes of the paper, in equal shares. Each mode names its default reward curve;
# give a mode another curve with `curve: { plugin: NAME, ... }`.
schema_version: 1
physics: { plugin: mujoco, timestep: 0.002, control_hz: 100 }
robot:
  urdf: robots/panda.urdf
  ee_link: panda_tcp
  finger_joints: [panda_finger_joint1]
scene:
  objects: [can, cup, lemon, apple, ball, box, bottle, mug, soup_can, juice_box, banana, pear]
  containers: [bowl, plate, basket]
cameras:
  - { name: exterior, width: 224, height: 224, fovy: 50, position: [1.3, 0.55, 0.95], target: [0.38, 0.0, 0.18] }
  - { name: wrist, width: 224, height: 224, fovy: 75, mount: panda_hand,
      position: [0.055, 0.0, 0.04], target: [0.01, 0.0, 0.2], up: [1, 0, 0] }
renderer: { plugin: mujoco_gl }
grasp: { plugin: antipodal, max_candidates: 50 }
planner: { plugin: ompl, algorithm: RRTConnect, max_checks: 30000 }
episode: { frame_hz: 20, d_place: 0.06 }
modes:
  - { plugin: success, weight: 1 }
  - { plugin: collision, weight: 1, curve: { plugin: mountain, half_life: 0.8 } }
  - { plugin: miss, weight: 1 }
  - { plugin: fall, weight: 1 }
  - { plugin: smooth, weight: 1 }
  - { plugin: recover, weight: 1 }
