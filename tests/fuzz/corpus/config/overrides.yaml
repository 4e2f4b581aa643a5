schema_version: 1
physics: { plugin: mujoco, timestep: 0.002 }
renderer: { plugin: mujoco_gl }
modes:
  - { plugin: success, weight: 2 }
  - { plugin: collision, weight: 1, curve: { plugin: mountain, half_life: 0.8 } }
episode: { frame_hz: 20, d_place: 0.06, return_home: true }
