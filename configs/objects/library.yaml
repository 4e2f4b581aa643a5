# The object library: graspable objects and goal containers. Each body's origin is its own
# reference point; the sampler rests it on the table from its lowest part. Sizes in metres,
# masses in kilograms; every object fits the Panda gripper's 8 cm opening on at least one axis.
objects:
  can:        { mass: 0.35, parts: [{ shape: cylinder, radius: 0.033, length: 0.12, rgba: [0.8, 0.12, 0.1, 1] }] }
  soup_can:   { mass: 0.3, display_name: soup can,
                parts: [{ shape: cylinder, radius: 0.034, length: 0.10, rgba: [0.9, 0.75, 0.2, 1] }] }
  tuna_can:   { mass: 0.17, display_name: tuna can,
                parts: [{ shape: cylinder, radius: 0.032, length: 0.035, rgba: [0.3, 0.45, 0.75, 1] }] }
  cup:        { mass: 0.12, parts: [{ shape: cylinder, radius: 0.035, length: 0.09, rgba: [0.95, 0.95, 0.92, 1] }] }
  jar:        { mass: 0.25, parts: [{ shape: cylinder, radius: 0.036, length: 0.08, rgba: [0.55, 0.3, 0.15, 1] },
                                   { shape: cylinder, radius: 0.03, length: 0.015, pos: [0, 0, 0.047], rgba: [0.85, 0.85, 0.85, 1] }] }
  bottle:     { mass: 0.3, parts: [{ shape: cylinder, radius: 0.03, length: 0.15, rgba: [0.15, 0.55, 0.25, 1] },
                                   { shape: cylinder, radius: 0.013, length: 0.05, pos: [0, 0, 0.1], rgba: [0.15, 0.55, 0.25, 1] }] }
  mug:        { mass: 0.3, parts: [{ shape: cylinder, radius: 0.036, length: 0.09, rgba: [0.2, 0.4, 0.8, 1] },
                                   { shape: box, size: [0.014, 0.014, 0.055], pos: [0.044, 0, 0], rgba: [0.2, 0.4, 0.8, 1] }] }
  lemon:      { mass: 0.1, parts: [{ shape: sphere, radius: 0.03, rgba: [0.95, 0.88, 0.15, 1] }] }
  apple:      { mass: 0.15, parts: [{ shape: sphere, radius: 0.035, rgba: [0.75, 0.08, 0.12, 1] }] }
  orange:     { mass: 0.15, parts: [{ shape: sphere, radius: 0.033, rgba: [1.0, 0.55, 0.05, 1] }] }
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
  marker:     { mass: 0.03, parts: [{ shape: capsule, radius: 0.014, length: 0.12, rpy: [0, 1.5708, 0], rgba: [0.1, 0.1, 0.1, 1] }] }
  hammer:     { mass: 0.3, parts: [{ shape: box, size: [0.16, 0.022, 0.022], rgba: [0.6, 0.4, 0.2, 1] },
                                   { shape: box, size: [0.03, 0.07, 0.03], pos: [0.08, 0, 0.004], rgba: [0.4, 0.4, 0.45, 1] }] }
  donut:      { mass: 0.08, parts: [{ shape: mesh, file: meshes/donut.obj, rgba: [0.85, 0.55, 0.3, 1] }] }
  pear:       { mass: 0.15, parts: [{ shape: mesh, file: meshes/pear.stl, scale: [0.88, 0.88, 1], rgba: [0.7, 0.85, 0.25, 1] }] }
  hex_nut:    { mass: 0.1, display_name: hex nut,
                parts: [{ shape: mesh, file: meshes/hex_nut.ply, rgba: [0.6, 0.6, 0.62, 1] }] }

  # Added with appearance randomisation: 51 more, 74 in all (masses of typical household items).
  tomato:     { mass: 0.12, parts: [{ shape: sphere, radius: 0.031, rgba: [0.85, 0.15, 0.1, 1] }] }
  plum:       { mass: 0.07, parts: [{ shape: sphere, radius: 0.026, rgba: [0.4, 0.1, 0.35, 1] }] }
  lime:       { mass: 0.06, parts: [{ shape: sphere, radius: 0.025, rgba: [0.35, 0.7, 0.15, 1] }] }
  potato:     { mass: 0.17, parts: [{ shape: sphere, radius: 0.032, rgba: [0.7, 0.55, 0.35, 1] }] }
  onion:      { mass: 0.15, parts: [{ shape: sphere, radius: 0.033, rgba: [0.8, 0.6, 0.35, 1] },
                                   { shape: cylinder, radius: 0.004, length: 0.012, pos: [0, 0, 0.036], rgba: [0.55, 0.45, 0.25, 1] }] }
  golf_ball:  { mass: 0.046, display_name: golf ball, parts: [{ shape: sphere, radius: 0.0214, rgba: [0.97, 0.97, 0.97, 1] }] }
  pool_ball:  { mass: 0.17, display_name: pool ball, parts: [{ shape: sphere, radius: 0.0286, rgba: [0.1, 0.2, 0.7, 1] }] }
  rubber_ball: { mass: 0.05, display_name: rubber ball, parts: [{ shape: sphere, radius: 0.03, rgba: [0.95, 0.3, 0.55, 1] }] }
  egg:        { mass: 0.06, parts: [{ shape: mesh, file: meshes/egg.obj, rgba: [0.96, 0.9, 0.8, 1] }] }
  avocado:    { mass: 0.2, parts: [{ shape: mesh, file: meshes/egg.obj, scale: [1.3, 1.3, 1.4], rgba: [0.2, 0.3, 0.1, 1] }] }
  bell_pepper: { mass: 0.15, display_name: bell pepper,
                 parts: [{ shape: mesh, file: meshes/bell_pepper.stl, rgba: [0.9, 0.2, 0.1, 1] }] }
  mushroom:   { mass: 0.03, parts: [{ shape: mesh, file: meshes/mushroom.obj, rgba: [0.85, 0.8, 0.72, 1] }] }
  carrot:     { mass: 0.07, parts: [{ shape: capsule, radius: 0.015, length: 0.12, rpy: [0, 1.5708, 0], rgba: [0.95, 0.5, 0.1, 1] }] }
  cucumber:   { mass: 0.2, parts: [{ shape: capsule, radius: 0.02, length: 0.15, rpy: [0, 1.5708, 0], rgba: [0.2, 0.45, 0.15, 1] }] }
  corn:       { mass: 0.2, display_name: corn cob,
                parts: [{ shape: capsule, radius: 0.022, length: 0.13, rpy: [0, 1.5708, 0], rgba: [0.95, 0.8, 0.25, 1] }] }
  yogurt:     { mass: 0.15, display_name: yogurt cup,
                parts: [{ shape: cylinder, radius: 0.032, length: 0.07, rgba: [0.95, 0.95, 0.98, 1] },
                        { shape: cylinder, radius: 0.033, length: 0.004, pos: [0, 0, 0.037], rgba: [0.7, 0.2, 0.5, 1] }] }
  spice_jar:  { mass: 0.08, display_name: spice jar,
                parts: [{ shape: cylinder, radius: 0.022, length: 0.08, rgba: [0.75, 0.35, 0.15, 1] },
                        { shape: cylinder, radius: 0.023, length: 0.018, pos: [0, 0, 0.049], rgba: [0.15, 0.15, 0.15, 1] }] }
  salt_shaker: { mass: 0.1, display_name: salt shaker,
                 parts: [{ shape: cylinder, radius: 0.02, length: 0.075, rgba: [0.92, 0.92, 0.95, 1] },
                         { shape: sphere, radius: 0.018, pos: [0, 0, 0.04], rgba: [0.7, 0.7, 0.72, 1] }] }
  paint_can:  { mass: 0.4, display_name: paint can,
                parts: [{ shape: cylinder, radius: 0.034, length: 0.085, rgba: [0.6, 0.62, 0.65, 1] }] }
  battery:    { mass: 0.14, display_name: battery,
                parts: [{ shape: cylinder, radius: 0.017, length: 0.06, rgba: [0.1, 0.1, 0.1, 1] },
                        { shape: cylinder, radius: 0.005, length: 0.004, pos: [0, 0, 0.032], rgba: [0.8, 0.8, 0.8, 1] }] }
  candle:     { mass: 0.2, parts: [{ shape: cylinder, radius: 0.025, length: 0.1, rgba: [0.95, 0.92, 0.85, 1] }] }
  glass:      { mass: 0.2, display_name: drinking glass,
                parts: [{ shape: cylinder, radius: 0.032, length: 0.11, rgba: [0.75, 0.85, 0.9, 1] }] }
  thermos:    { mass: 0.35, parts: [{ shape: cylinder, radius: 0.03, length: 0.16, rgba: [0.25, 0.35, 0.3, 1] },
                                   { shape: cylinder, radius: 0.027, length: 0.03, pos: [0, 0, 0.095], rgba: [0.1, 0.1, 0.1, 1] }] }
  pill_bottle: { mass: 0.05, display_name: pill bottle,
                 parts: [{ shape: cylinder, radius: 0.02, length: 0.065, rgba: [0.9, 0.5, 0.1, 1] },
                         { shape: cylinder, radius: 0.021, length: 0.015, pos: [0, 0, 0.04], rgba: [0.95, 0.95, 0.95, 1] }] }
  tin:        { mass: 0.1, display_name: round tin,
                parts: [{ shape: cylinder, radius: 0.034, length: 0.04, rgba: [0.7, 0.15, 0.2, 1] }] }
  peanut_butter: { mass: 0.45, display_name: jar of peanut butter,
                   parts: [{ shape: cylinder, radius: 0.034, length: 0.09, rgba: [0.6, 0.4, 0.2, 1] },
                           { shape: cylinder, radius: 0.032, length: 0.015, pos: [0, 0, 0.052], rgba: [0.85, 0.2, 0.15, 1] }] }
  lipstick:   { mass: 0.03, parts: [{ shape: cylinder, radius: 0.011, length: 0.075, rgba: [0.15, 0.1, 0.12, 1] }] }
  cube:       { mass: 0.04, display_name: toy cube,
                parts: [{ shape: box, size: [0.04, 0.04, 0.04], rgba: [0.9, 0.2, 0.2, 1] }] }
  puzzle_cube: { mass: 0.1, display_name: puzzle cube,
                 parts: [{ shape: box, size: [0.056, 0.056, 0.056], rgba: [0.95, 0.85, 0.1, 1] }] }
  sponge:     { mass: 0.02, parts: [{ shape: box, size: [0.09, 0.06, 0.03], rgba: [0.95, 0.85, 0.3, 1] }] }
  eraser:     { mass: 0.03, parts: [{ shape: box, size: [0.06, 0.03, 0.025], rgba: [0.95, 0.6, 0.65, 1] }] }
  tea_box:    { mass: 0.1, display_name: tea box,
                parts: [{ shape: box, size: [0.12, 0.06, 0.07], rgba: [0.3, 0.55, 0.35, 1] }] }
  butter:     { mass: 0.25, display_name: pack of butter,
                parts: [{ shape: box, size: [0.11, 0.055, 0.045], rgba: [0.98, 0.92, 0.6, 1] }] }
  milk_carton: { mass: 0.3, display_name: milk carton,
                 parts: [{ shape: box, size: [0.06, 0.06, 0.12], rgba: [0.95, 0.95, 0.97, 1] },
                         { shape: box, size: [0.06, 0.012, 0.02], pos: [0, 0, 0.07], rgba: [0.2, 0.4, 0.85, 1] }] }
  toothpaste: { mass: 0.1, parts: [{ shape: box, size: [0.16, 0.04, 0.03], rgba: [0.95, 0.95, 0.95, 1] },
                                  { shape: cylinder, radius: 0.01, length: 0.02, pos: [0.09, 0, 0], rpy: [0, 1.5708, 0], rgba: [0.2, 0.4, 0.85, 1] }] }
  flashlight: { mass: 0.15, parts: [{ shape: cylinder, radius: 0.016, length: 0.12, rpy: [0, 1.5708, 0], rgba: [0.15, 0.15, 0.18, 1] },
                                   { shape: cylinder, radius: 0.021, length: 0.03, pos: [0.07, 0, 0], rpy: [0, 1.5708, 0], rgba: [0.6, 0.6, 0.62, 1] }] }
  screwdriver: { mass: 0.08, parts: [{ shape: capsule, radius: 0.014, length: 0.08, rpy: [0, 1.5708, 0], rgba: [0.9, 0.25, 0.1, 1] },
                                    { shape: cylinder, radius: 0.0035, length: 0.08, pos: [0.085, 0, -0.01], rpy: [0, 1.5708, 0], rgba: [0.7, 0.7, 0.72, 1] }] }
  dumbbell:   { mass: 0.2, display_name: toy dumbbell,
                parts: [{ shape: cylinder, radius: 0.01, length: 0.1, rpy: [0, 1.5708, 0], rgba: [0.4, 0.4, 0.45, 1] },
                        { shape: sphere, radius: 0.022, pos: [0.06, 0, 0], rgba: [0.2, 0.2, 0.25, 1] },
                        { shape: sphere, radius: 0.022, pos: [-0.06, 0, 0], rgba: [0.2, 0.2, 0.25, 1] }] }
  toy_car:    { mass: 0.12, display_name: toy car,
                parts: [{ shape: box, size: [0.1, 0.045, 0.03], pos: [0, 0, 0.008], rgba: [0.1, 0.45, 0.85, 1] },
                        { shape: box, size: [0.05, 0.04, 0.02], pos: [-0.01, 0, 0.032], rgba: [0.1, 0.45, 0.85, 1] },
                        { shape: cylinder, radius: 0.012, length: 0.008, pos: [0.032, 0.026, -0.008], rpy: [1.5708, 0, 0], rgba: [0.1, 0.1, 0.1, 1] },
                        { shape: cylinder, radius: 0.012, length: 0.008, pos: [0.032, -0.026, -0.008], rpy: [1.5708, 0, 0], rgba: [0.1, 0.1, 0.1, 1] },
                        { shape: cylinder, radius: 0.012, length: 0.008, pos: [-0.032, 0.026, -0.008], rpy: [1.5708, 0, 0], rgba: [0.1, 0.1, 0.1, 1] },
                        { shape: cylinder, radius: 0.012, length: 0.008, pos: [-0.032, -0.026, -0.008], rpy: [1.5708, 0, 0], rgba: [0.1, 0.1, 0.1, 1] }] }
  rubber_duck: { mass: 0.05, display_name: rubber duck,
                 parts: [{ shape: sphere, radius: 0.03, rgba: [0.98, 0.85, 0.1, 1] },
                         { shape: sphere, radius: 0.017, pos: [0.018, 0, 0.035], rgba: [0.98, 0.85, 0.1, 1] },
                         { shape: box, size: [0.016, 0.01, 0.006], pos: [0.039, 0, 0.034], rgba: [0.95, 0.45, 0.1, 1] }] }
  l_block:    { mass: 0.1, display_name: L-shaped block,
                parts: [{ shape: box, size: [0.07, 0.03, 0.03], rgba: [0.2, 0.7, 0.4, 1] },
                        { shape: box, size: [0.03, 0.035, 0.03], pos: [0.02, 0.0325, 0], rgba: [0.2, 0.7, 0.4, 1] }] }
  t_block:    { mass: 0.1, display_name: T-shaped block,
                parts: [{ shape: box, size: [0.09, 0.03, 0.03], rgba: [0.7, 0.3, 0.8, 1] },
                        { shape: box, size: [0.03, 0.04, 0.03], pos: [0, 0.035, 0], rgba: [0.7, 0.3, 0.8, 1] }] }
  vase:       { mass: 0.3, parts: [{ shape: mesh, file: meshes/vase.obj, rgba: [0.3, 0.5, 0.7, 1] }] }
  chess_pawn: { mass: 0.04, display_name: chess pawn,
                parts: [{ shape: mesh, file: meshes/chess_pawn.obj, rgba: [0.1, 0.1, 0.1, 1] }] }
  bowling_pin: { mass: 0.1, display_name: toy bowling pin,
                 parts: [{ shape: mesh, file: meshes/bowling_pin.obj, rgba: [0.97, 0.97, 0.95, 1] }] }
  bell:       { mass: 0.12, parts: [{ shape: mesh, file: meshes/bell.ply, rgba: [0.85, 0.7, 0.25, 1] }] }
  toy_cone:   { mass: 0.05, display_name: toy traffic cone,
                parts: [{ shape: mesh, file: meshes/cone.stl, rgba: [1.0, 0.45, 0.05, 1] }] }
  tape_roll:  { mass: 0.08, display_name: roll of tape,
                parts: [{ shape: mesh, file: meshes/tape_roll.obj, rgba: [0.6, 0.55, 0.5, 1] }] }
  hex_prism:  { mass: 0.1, display_name: hexagonal block,
                parts: [{ shape: mesh, file: meshes/hex_prism.ply, rgba: [0.3, 0.6, 0.9, 1] }] }
  triangle_block: { mass: 0.05, display_name: triangular block,
                    parts: [{ shape: mesh, file: meshes/triangle_prism.obj, rpy: [1.5708, 0, 0], rgba: [0.9, 0.3, 0.3, 1] }] }
  star_block: { mass: 0.04, display_name: star-shaped block,
                parts: [{ shape: mesh, file: meshes/star_prism.obj, rgba: [0.95, 0.8, 0.1, 1] }] }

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
