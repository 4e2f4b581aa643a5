# Every appearance randomisation on (the `appearance:` section), with two distractors on the table,
# over all six failure modes: textures (procedural and the image textures of configs/textures/,
# made by tools/generate_textures.py), materials, colours of the scene and the robot, one to three
# lights with colour, suns and shadows, and the exterior camera's pose and field of view jittered
# per episode. What each episode drew is stored in its HDF5 group (attribute "appearance", and
# cameras/<name>/intrinsics, extrinsics). The textures of randomized_heldout.yaml are never used here.
schema_version: 1
physics: { plugin: mujoco, timestep: 0.002, control_hz: 100 }
robot:
  urdf: robots/panda.urdf
  ee_link: panda_tcp
  finger_joints: [panda_finger_joint1]
scene:
  objects: [can, cup, lemon, apple, ball, box, bottle, mug, soup_can, juice_box, banana, pear]
  containers: [bowl, plate, basket]
  distractors: 2
appearance:
  table_textures: [checker, gradient, noise, textures/wood_light.png, textures/wood_dark.png, textures/marble.png,
                   textures/concrete.png, textures/fabric_blue.png, textures/tiles_white.png]
  floor_textures: [checker, noise, textures/granite.png, textures/cork.png, textures/fabric_red.png]
  object_textures: [checker, noise, gradient, textures/stripes_yellow.png]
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
