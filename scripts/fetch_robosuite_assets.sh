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
version=1.5.2
cache=${DENSEREWARD_ASSET_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/densereward}/robosuite-$version
assets=$cache/assets
if [ ! -f "$assets/robots/panda/robot.xml" ] || [ ! -f "$assets/arenas/table_arena.xml" ]; then
  rm -rf "$cache/wheel" "$cache/unpacking" && mkdir -p "$cache/wheel"
  python=python3
  python3 -m pip --version > /dev/null 2>&1 || python=/usr/bin/python3
  "$python" -m pip download --quiet --no-deps --only-binary=:all: -d "$cache/wheel" "robosuite==$version" >&2
  /usr/bin/python3 -c "
import sys, zipfile, glob
with zipfile.ZipFile(glob.glob(sys.argv[1] + '/robosuite-*.whl')[0]) as z:
    z.extractall(sys.argv[2], [n for n in z.namelist() if n.startswith('robosuite/models/assets/')])
" "$cache/wheel" "$cache/unpacking"
  rm -rf "$assets" && mv "$cache/unpacking/robosuite/models/assets" "$assets"  # whole, or not there at all
  rm -rf "$cache/wheel" "$cache/unpacking"
fi
echo "$assets"
