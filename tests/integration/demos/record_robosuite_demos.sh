#!/usr/bin/env bash
# The demonstrations `densereward label` and its importer are tested on: robosuite's Lift and
# PickPlaceCan, recorded by robosuite itself (tools/robosuite_demos.py, in the robosuite virtual
# environment of scripts/python_env.sh) from a scripted policy, with robosuite's own view of every
# recorded state beside them (reference.hdf5). Made once per machine and cached, keyed on the tool
# and the requirements; never committed. Writes the folder that holds lift/ and pickplacecan/ into
# OUT_FILE. Usage: record_robosuite_demos.sh SOURCE_DIR OUT_FILE
set -euo pipefail
src=$1 out_file=$2
key=$(cat "$src/tools/robosuite_demos.py" "$src/tests/python/robosuite_requirements.txt" | sha256sum | cut -c1-12)
cache=${XDG_CACHE_HOME:-$HOME/.cache}/densereward/robosuite-demos-$key
if [ ! -f "$cache/.complete" ]; then
  python=$(bash "$src/scripts/python_env.sh" robosuite)
  rm -rf "$cache" "$(dirname "$cache")"/robosuite-demos-* && mkdir -p "$cache"
  for env in Lift PickPlaceCan; do
    dir=$cache/$(echo "$env" | tr '[:upper:]' '[:lower:]')
    "$python" "$src/tools/robosuite_demos.py" --env "$env" --demos 20 --seed 1 --out "$dir" > "$cache/$env.log" 2>&1 \
      || { tail -20 "$cache/$env.log"; echo "recording $env demonstrations failed"; exit 1; }
  done
  touch "$cache/.complete"
fi
mkdir -p "$(dirname "$out_file")"
echo "$cache" > "$out_file"
