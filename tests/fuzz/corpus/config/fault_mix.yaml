# The default scene with a deliberately faulting plugin in the mix (tests/fixtures/plugins/
# fault_mode.cpp, found with --plugin-path build/tests/fixtures/faults). Tests pick the fault
# with --set modes.1.fault=... and modes.1.every=N.
schema_version: 1
physics: { plugin: mujoco, timestep: 0.002, control_hz: 100 }
robot:
  urdf: ../../../configs/robots/panda.urdf
  ee_link: panda_tcp
  finger_joints: [panda_finger_joint1]
scene:
  objects: [can, cup, lemon, apple, ball, box, bottle, mug, soup_can, juice_box, banana, pear]
  containers: [bowl, plate, basket]
  object_library: ../../../configs/objects/library.yaml
cameras:
  - { name: exterior, width: 96, height: 96, fovy: 50, position: [1.3, 0.55, 0.95], target: [0.38, 0.0, 0.18] }
renderer: { plugin: mujoco_gl }
grasp: { plugin: antipodal, max_candidates: 50 }
planner: { plugin: ompl, algorithm: RRTConnect, time_limit: 1.0 }
episode: { frame_hz: 20, d_place: 0.06 }
modes:
  - { plugin: success, weight: 1 }
  - { plugin: fault, weight: 1, fault: segv, every: 3 }
