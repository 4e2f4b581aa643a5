# All six failure modes on Simbody 3.7: the same scene, robot, cameras, renderer and modes as
# all_modes.yaml; only the physics block differs. Equivalent to
#   densereward generate configs/all_modes.yaml --set physics.plugin=simbody
# The keys below are the plugin's defaults, spelled out (`densereward plugins describe simbody`).
# Simbody integrates compliant contact with error control: expect about 0.2-0.5x real time.
schema_version: 1
physics:
  plugin: simbody
  timestep: 0.002      # the control and recording grid; the integrator picks its own steps
  control_hz: 100
  accuracy: 0.001
  stiffness: 1.0e7
  dissipation: 1.0
  transition_velocity: 0.01
  thickness: 0.002
  mesh_edge: 0.008
  grip_force: 10.0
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
