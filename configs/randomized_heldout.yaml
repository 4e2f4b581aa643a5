# A held-out appearance set for configs/randomized.yaml: objects, image textures and an exterior
# camera pose that randomized.yaml never uses (the table and floor textures below are the two of
# configs/textures/ it leaves out; the objects are none of its twelve; the exterior camera looks from
# the other side of the table), for measuring how a reward model trained on plain or randomised
# scenes transfers to appearances it has not seen. Procedural textures (checker, gradient, noise)
# are drawn with new colours but are the same kinds as in training, so they are left out here.
schema_version: 1
physics: { plugin: mujoco, timestep: 0.002, control_hz: 100 }
robot:
  urdf: robots/panda.urdf
  ee_link: panda_tcp
  finger_joints: [panda_finger_joint1]
scene:
  objects: [tomato, potato, yogurt, spice_jar, paint_can, glass, cube, tea_box, milk_carton, rubber_duck, vase, bell]
  containers: [bowl, plate, basket]
  distractors: 2
appearance:
  table_textures: [textures/fabric_green.png, textures/tiles_blue.png]
  floor_textures: [textures/tiles_blue.png, textures/fabric_green.png]
  object_textures: [textures/fabric_green.png]
  object_texture_share: 0.3
  table_texture_repeat: [2, 6]
  object_texture_repeat: [15, 40]
  color_jitter: 0.2
  robot_color_jitter: 0.25
  specular: [0.1, 0.9]
  shininess: [0.1, 0.9]
  lights: [1, 2]
  light_intensity: [0.35, 0.8]
  light_color_jitter: 0.15
  light_position_jitter: 0.4
  directional_share: 0.2
  shadow_share: 0.15
  camera_position_jitter: 0.08
  camera_target_jitter: 0.04
  camera_fovy_jitter: 4
cameras:
  - { name: exterior, width: 224, height: 224, fovy: 50, position: [1.25, -0.6, 0.9], target: [0.4, 0.02, 0.15] }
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
