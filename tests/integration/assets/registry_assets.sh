#!/usr/bin/env bash
# Robots and objects written by others: pybullet_data (the assets shipped in pybullet's wheel on PyPI,
# fetched here, never committed) gives an arm whose URDF and mesh layout differ from the shipped
# one (Franka's Panda as pybullet describes it: package://meshes/... OBJ collision and visual
# meshes, other finger links, a grasp-target link) and objects with off-centre origins and other
# up-axes. With them `generate` must accept episodes of all six modes and of each of five objects,
# and an arm without a gripper (pybullet's KUKA iiwa) must be refused before the first attempt.
# Usage: registry_assets.sh DENSEREWARD_BINARY WORK_DIR
set -euo pipefail
cli=$1 work=$2
rm -rf "$work" && mkdir -p "$work"

# The wheel's data, downloaded once per machine (cached like the ccache).
assets=$(bash "$(dirname "$0")/../../../scripts/fetch_wheel_data.sh" pybullet 3.2.7 pybullet_data franka_panda/panda.urdf)

# Five objects, none centred on its origin, two modelled Y-up. Mass and inertia of the URDF objects
# come from their URDFs (pybullet_data's declare placeholder inertias, replaced with a warning).
cat > "$work/library.yaml" <<EOF
objects:
  # Collada-born duck: Y-up, its origin 0.5 cm below and 0.7 cm beside its geometry.
  duck: { urdf: $assets/duck_vhacd.urdf, rpy: [1.5708, 0, 0], display_name: rubber duck }
  # Teddy bear: every vertex on the positive side of its origin (3 to 11 cm away).
  teddy: { urdf: $assets/teddy_vhacd.urdf, display_name: teddy bear }
  # Lego brick: origin at a top corner, the brick below it.
  lego: { urdf: $assets/lego/lego.urdf, mass: 0.05, display_name: lego brick }
  # Stanford bunny as a bare mesh: Y-up, scaled from its own units.
  bunny: { mass: 0.1, parts: [{ shape: mesh, file: $assets/bunny.obj, scale: [0.04, 0.04, 0.04], rpy: [1.5708, 0, 0] }] }
  # A mug as a bare mesh: origin at its base, 2 cm from its middle (the handle's side), scaled to fit the hand.
  mug: { mass: 0.2, parts: [{ shape: mesh, file: $assets/objects/mug_col.obj, scale: [0.8, 0.8, 0.8] }] }
containers:
  # A box whose origin lies near one of its corners (6 cm and 4 cm off its middle): episodes carry the
  # object over its middle, and Place is measured to it.
  bowl:
    parts:
      - { shape: cylinder, radius: 0.07, length: 0.01, pos: [0.06, 0.04, 0], rgba: [0.85, 0.3, 0.25, 1] }
      - { shape: box, size: [0.14, 0.01, 0.05], pos: [0.06, 0.11, 0.02] }
      - { shape: box, size: [0.14, 0.01, 0.05], pos: [0.06, -0.03, 0.02] }
      - { shape: box, size: [0.01, 0.14, 0.05], pos: [0.13, 0.04, 0.02] }
      - { shape: box, size: [0.01, 0.14, 0.05], pos: [-0.01, 0.04, 0.02] }
  plate: { preposition: on, parts: [{ shape: cylinder, radius: 0.11, length: 0.012 }] }
EOF
robot="{ urdf: $assets/franka_panda/panda.urdf, ee_link: panda_grasptarget, finger_joints: [panda_finger_joint1] }"
sed -e "s|^robot:.*|robot: $robot|" -e '/^  urdf: robots/d' -e '/^  ee_link: /d' -e '/^  finger_joints: /d' \
    -e "s|^scene:.*|scene: { object_library: $work/library.yaml, objects: [duck, teddy, lego, bunny, mug], containers: [bowl, plate] }|" \
    -e '/^  objects: \[can/d' -e '/^  containers: \[bowl/d' \
    "$(dirname "$0")/../../../configs/all_modes.yaml" > "$work/assets.yaml"

"$cli" config check "$work/assets.yaml" > "$work/check.txt" 2>&1 || { cat "$work/check.txt"; exit 1; }
grep -q "uses the inertia of its collision geometry" "$work/check.txt" \
  || { cat "$work/check.txt"; echo "no warning for pybullet_data's placeholder inertias"; exit 1; }

# Five episodes a mode: every mode and every object must give accepted episodes.
"$cli" generate "$work/assets.yaml" --episodes-per-mode 5 --seed 3 --workers 2 --no-previews --out "$work/ds" \
  > "$work/log.txt" 2>&1 || { cat "$work/log.txt"; exit 1; }
/usr/bin/python3 - "$work/ds" <<'EOF'
import collections, glob, json, sys
import h5py
import numpy as np
text = lambda v: v.decode() if isinstance(v, bytes) else str(v)
modes, objects = collections.Counter(), collections.Counter()
for shard in sorted(glob.glob(sys.argv[1] + "/data_*.hdf5")):
    with h5py.File(shard, "r") as f:
        for name, demo in f["data"].items():
            modes[text(demo.attrs["failure_mode"])] += 1
            objects[text(demo.attrs["object"])] += 1
            # The bowl's region lies 7.2 cm from its origin: the stored centre says where, and a
            # success ends there, inside the bowl's 14 cm square, not at its origin.
            origin = np.array(json.loads(demo.attrs["container_pose"])["position"])
            centre = np.array(json.loads(demo.attrs["container_centre"]))
            offset = np.linalg.norm((centre - origin)[:2])
            expected = 0.0721 if text(demo.attrs["container"]) == "bowl" else 0.0
            assert abs(offset - expected) < 1e-3, f"{name}: container centre {offset:.4f} m from its origin, not {expected}"
            if text(demo.attrs["failure_mode"]) == "success" and text(demo.attrs["container"]) == "bowl":
                last = demo["obs"]["object_pos"][-1]
                assert np.linalg.norm(last[:2] - centre[:2]) < 0.07, f"{name}: the object ends at {last}, centre {centre}"
print("accepted by mode:", dict(modes))
print("accepted by object:", dict(objects))
missing = [m for m in ("success", "collision", "miss", "fall", "smooth", "recover") if modes[m] == 0]
assert not missing, f"no accepted episode of {missing}"
assert len(objects) == 5, f"objects with no accepted episode: {set(['duck', 'teddy', 'lego', 'bunny', 'mug']) - set(objects)}"
EOF

# An arm without a gripper (pybullet's KUKA iiwa): refused by config check and by generate before the
# first attempt, whether no finger joint is named or one the URDF lacks.
kuka="urdf: $assets/kuka_iiwa/model.urdf, ee_link: lbr_iiwa_link_7, home: [0, 0.5, 0, -1.5, 0, 1.0, 0]"
for fingers in "[]" "[finger_joint]"; do
  sed -e "s|^robot:.*|robot: { $kuka, finger_joints: $fingers }|" "$work/assets.yaml" > "$work/kuka.yaml"
  want="robot.finger_joints is empty: episodes grasp with a parallel gripper"
  [ "$fingers" = "[]" ] || want="robot.finger_joints: '$assets/kuka_iiwa/model.urdf' has no joint 'finger_joint'"
  for cmd in check generate; do
    set +e
    if [ $cmd = check ]; then "$cli" config check "$work/kuka.yaml"; else
      "$cli" generate "$work/kuka.yaml" --episodes 2 --out "$work/kuka_ds"; fi > "$work/kuka.txt" 2>&1
    rc=$?
    set -e
    [ "$rc" != 0 ] && grep -qF "$want" "$work/kuka.txt" && [ ! -e "$work/kuka_ds/journal.jsonl" ] \
      || { cat "$work/kuka.txt"; echo "$cmd: the arm without a gripper (finger_joints: $fingers) was not refused up front (rc $rc)"; exit 1; }
  done
done
echo "registry assets: ok"
