# The object library: graspable objects and goal containers. Each body's origin is its own
# reference point; the sampler rests it on the table from its lowest part. Sizes in metres,
# masses in kilograms; every object fits the Panda gripper's 8 cm opening on at least one axis.
objects:
  can:        { mass: 0.35, parts: [{ shape: cylinder, radius: 0.033, length: 0.12, rgba: [0.8, 0.12, 0.1, 1] }] }
  soup_can:   { mass: 0.3, display_name: soup can,
                parts: [{ shape: cylinder, radius: 0.034, length: 0.10, rgba: [0.9, 0.75, 0.2, 1] }] }
  tuna_can:   { mass: 0.17, display_name: tuna can,
                parts: [{ shape: cylinder, radius: 0.036, length: 0.035, rgba: [0.3, 0.45, 0.75, 1] }] }
  cup:        { mass: 0.12, parts: [{ shape: cylinder, radius: 0.035, length: 0.09, rgba: [0.95, 0.95, 0.92, 1] }] }
  jar:        { mass: 0.25, parts: [{ shape: cylinder, radius: 0.036, length: 0.08, rgba: [0.55, 0.3, 0.15, 1] },
                                   { shape: cylinder, radius: 0.03, length: 0.015, pos: [0, 0, 0.047], rgba: [0.85, 0.85, 0.85, 1] }] }
  bottle:     { mass: 0.3, parts: [{ shape: cylinder, radius: 0.03, length: 0.15, rgba: [0.15, 0.55, 0.25, 1] },
                                   { shape: cylinder, radius: 0.013, length: 0.05, pos: [0, 0, 0.1], rgba: [0.15, 0.55, 0.25, 1] }] }
  mug:        { mass: 0.3, parts: [{ shape: cylinder, radius: 0.036, length: 0.09, rgba: [0.2, 0.4, 0.8, 1] },
                                   { shape: box, size: [0.014, 0.014, 0.055], pos: [0.044, 0, 0], rgba: [0.2, 0.4, 0.8, 1] }] }
  lemon:      { mass: 0.1, parts: [{ shape: sphere, radius: 0.03, rgba: [0.95, 0.88, 0.15, 1] }] }
  apple:      { mass: 0.15, parts: [{ shape: sphere, radius: 0.035, rgba: [0.75, 0.08, 0.12, 1] }] }
  orange:     { mass: 0.15, parts: [{ shape: sphere, radius: 0.036, rgba: [1.0, 0.55, 0.05, 1] }] }
  peach:      { mass: 0.12, parts: [{ shape: sphere, radius: 0.031, rgba: [1.0, 0.7, 0.5, 1] }] }
  ball:       { mass: 0.06, display_name: tennis ball,
                parts: [{ shape: sphere, radius: 0.033, rgba: [0.8, 0.95, 0.2, 1] }] }
  box:        { mass: 0.2, parts: [{ shape: box, size: [0.05, 0.05, 0.05], rgba: [0.85, 0.45, 0.15, 1] }] }
  dice:       { mass: 0.05, parts: [{ shape: box, size: [0.035, 0.035, 0.035], rgba: [0.95, 0.95, 0.95, 1] }] }
  block:      { mass: 0.2, parts: [{ shape: box, size: [0.08, 0.04, 0.04], rgba: [0.2, 0.3, 0.85, 1] }] }
  juice_box:  { mass: 0.25, display_name: juice box,
                parts: [{ shape: box, size: [0.06, 0.04, 0.1], rgba: [0.95, 0.6, 0.1, 1] }] }
  soap:       { mass: 0.12, display_name: bar of soap,
                parts: [{ shape: box, size: [0.09, 0.05, 0.03], rgba: [0.6, 0.85, 0.9, 1] }] }
  banana:     { mass: 0.12, parts: [{ shape: capsule, radius: 0.018, length: 0.12, rpy: [0, 1.5708, 0], rgba: [0.98, 0.85, 0.2, 1] }] }
  marker:     { mass: 0.03, parts: [{ shape: capsule, radius: 0.011, length: 0.12, rpy: [0, 1.5708, 0], rgba: [0.1, 0.1, 0.1, 1] }] }
  hammer:     { mass: 0.3, parts: [{ shape: box, size: [0.16, 0.022, 0.022], rgba: [0.6, 0.4, 0.2, 1] },
                                   { shape: box, size: [0.03, 0.07, 0.03], pos: [0.08, 0, 0.004], rgba: [0.4, 0.4, 0.45, 1] }] }
  donut:      { mass: 0.08, parts: [{ shape: mesh, file: meshes/donut.obj, rgba: [0.85, 0.55, 0.3, 1] }] }
  pear:       { mass: 0.15, parts: [{ shape: mesh, file: meshes/pear.stl, rgba: [0.7, 0.85, 0.25, 1] }] }
  hex_nut:    { mass: 0.1, display_name: hex nut,
                parts: [{ shape: mesh, file: meshes/hex_nut.ply, rgba: [0.6, 0.6, 0.62, 1] }] }

containers:
  plate:
    preposition: on
    parts:
      - { shape: cylinder, radius: 0.11, length: 0.012, rgba: [0.95, 0.95, 0.95, 1] }
  bowl:
    parts:
      - { shape: cylinder, radius: 0.07, length: 0.01, rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [0.085, 0, 0.02], rpy: [0, 0, 1.5708], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [0.0736, 0.0425, 0.02], rpy: [0, 0, 2.0944], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [0.0425, 0.0736, 0.02], rpy: [0, 0, 2.618], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [0, 0.085, 0.02], rpy: [0, 0, 0], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [-0.0425, 0.0736, 0.02], rpy: [0, 0, 0.5236], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [-0.0736, 0.0425, 0.02], rpy: [0, 0, 1.0472], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [-0.085, 0, 0.02], rpy: [0, 0, 1.5708], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [-0.0736, -0.0425, 0.02], rpy: [0, 0, 2.0944], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [-0.0425, -0.0736, 0.02], rpy: [0, 0, 2.618], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [0, -0.085, 0.02], rpy: [0, 0, 0], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [0.0425, -0.0736, 0.02], rpy: [0, 0, 0.5236], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.05, 0.012, 0.05], pos: [0.0736, -0.0425, 0.02], rpy: [0, 0, 1.0472], rgba: [0.85, 0.3, 0.25, 1] }
  basket:
    parts:
      - { shape: box, size: [0.2, 0.16, 0.01], rgba: [0.6, 0.45, 0.25, 1] }
      - { shape: box, size: [0.2, 0.01, 0.07], pos: [0, 0.075, 0.03], rgba: [0.6, 0.45, 0.25, 1] }
      - { shape: box, size: [0.2, 0.01, 0.07], pos: [0, -0.075, 0.03], rgba: [0.6, 0.45, 0.25, 1] }
      - { shape: box, size: [0.01, 0.16, 0.07], pos: [0.095, 0, 0.03], rgba: [0.6, 0.45, 0.25, 1] }
      - { shape: box, size: [0.01, 0.16, 0.07], pos: [-0.095, 0, 0.03], rpy: [0, 0, 0], rgba: [0.6, 0.45, 0.25, 1] }
  tray:
    preposition: on
    parts:
      - { shape: box, size: [0.22, 0.16, 0.008], rgba: [0.25, 0.25, 0.28, 1] }
      - { shape: box, size: [0.22, 0.008, 0.02], pos: [0, 0.076, 0.006], rgba: [0.25, 0.25, 0.28, 1] }
      - { shape: box, size: [0.22, 0.008, 0.02], pos: [0, -0.076, 0.006], rgba: [0.25, 0.25, 0.28, 1] }
      - { shape: box, size: [0.008, 0.16, 0.02], pos: [0.106, 0, 0.006], rgba: [0.25, 0.25, 0.28, 1] }
      - { shape: box, size: [0.008, 0.16, 0.02], pos: [-0.106, 0, 0.006], rgba: [0.25, 0.25, 0.28, 1] }
