# The paper's MPC evaluation: tasks can, cup and lemon on a table with a plate; 10 episodes of 15
# decision steps; 28 candidates per step (27 end-effector translations of +-d, one gripper toggle).
# Built-in rows: ideal (true distance), oracle_label (the dataset's label of the candidate's
# state), oracle_distance (1 - d/d0: ideal's choices by construction); any scorer plugin besides
# (random: a random choice; constant and time_linear tie every candidate, so theirs is one too):
#   densereward mpc configs/mpc.yaml --scorer oracle_label --scorer random --scorer constant --scorer ideal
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
mpc: { episodes: 10, steps: 15, d: 0.05, tasks: [can, cup, lemon], container: plate, action_time: 0.4, camera: exterior }
episode: { frame_hz: 20, d_place: 0.06 }   # the timeline the history is picked from, and the labels
