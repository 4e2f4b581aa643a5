# The reinforcement-learning environment (Python: densereward.Env, gymnasium id
# densereward/PickLift-v0 and densereward/PickPlace-v0): the paper's table scene with a plate,
# one of can, cup, lemon per episode (picked by the reset seed), on MuJoCo.
# Rewards (rl.reward): sparse (1 when the goal is first reached), dense (the scorer's score every
# step), ppo (alpha * sparse + beta * score at the end of every chunk of `chunk` steps; beta
# = chunk / max_steps unless set), dsrl (-1 + score; the final step of a success gets the score),
# shaped (sparse + shaping_lambda * (gamma * score' - score): potential-based, the recommended
# dense form; dense and ppo pay lingering short of the goal, `config check` warns).
# The scorer is any scorer plugin: oracle (the dataset's label of the state), learned
# (--set scorer.model=FILE), openai_vlm (--set scorer.url=...).
schema_version: 1
physics: { plugin: mujoco, timestep: 0.002, control_hz: 100 }
robot:
  urdf: robots/panda.urdf
  ee_link: panda_tcp
  finger_joints: [panda_finger_joint1]
cameras:
  - { name: exterior, width: 224, height: 224, fovy: 50, position: [1.3, 0.55, 0.95], target: [0.38, 0.0, 0.18] }
  - { name: wrist, width: 224, height: 224, fovy: 75, mount: panda_hand,
      position: [0.055, 0.0, 0.04], target: [0.01, 0.0, 0.2], up: [1, 0, 0] }
renderer: { plugin: mujoco_gl }
episode: { frame_hz: 20, d_place: 0.06 }
rl:
  tasks: [can, cup, lemon]
  container: plate
  goal: lift            # lift: held 5 cm above its rest; place: in the plate, let go
  lift_height: 0.05
  control_hz: 20
  max_steps: 100
  max_translation: 0.02
  privileged: true
  cameras: []           # e.g. [exterior]: a (image_size, image_size, 3) image per camera
  image_size: 64
  reward: sparse
  scorer: oracle
  chunk: 5
  alpha: 1.0
