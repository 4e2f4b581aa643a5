#!/usr/bin/env bash
# Fetches robosuite's models (robots, grippers, arenas, objects, textures: its models/assets, MJCF
# and meshes, from robosuite's wheel on PyPI) once per machine into the cache, and prints that
# folder. Nothing is committed or installed: the wheel is only unpacked. `densereward label
# --assets` finds a demonstration's assets there when the paths it recorded are not on this machine.
#   bash scripts/fetch_robosuite_assets.sh            # prints e.g. ~/.cache/densereward/robosuite-1.5.2/assets
#   densereward generate configs/all_modes.yaml \
#     --set robot.mjcf=ASSETS/robots/panda/robot.xml --set robot.gripper_mjcf=ASSETS/grippers/panda_gripper.xml ...
# (docs/robots-scenes-cameras.md gives the whole robot: section.)
set -euo pipefail
bash "$(dirname "$0")/fetch_wheel_data.sh" robosuite 1.5.2 robosuite/models/assets robots/panda/robot.xml
