#!/usr/bin/env bash
# The reference for what MPC's d_min means: scripted success episodes of the MPC tasks' objects
# (can, cup, lemon) with its container (the plate) on the steer experiment's physics, and the
# TCP-object distance at their first contact, lift-off and minimum (dmin_reference.py).
# Usage: experiments/steer/dmin_reference.sh [OUT] (environment: EPISODES, default 150; SEED, default
#        hashed by `generate` from 4; WORKERS; DENSEREWARD)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$(realpath -m "${1:-$root/out/dmin_reference}")
cli=${DENSEREWARD:-$root/build/bin/densereward}
if ! [ -f "$out/data/stats.json" ] || [ -d "$out/data/pending" ]; then
  if [ -f "$out/data/run.json" ]; then
    "$cli" generate "$root/configs/steer.yaml" --resume "$out/data" --workers "${WORKERS:-2}"
  else
    "$cli" generate "$root/configs/steer.yaml" --episodes "${EPISODES:-150}" --seed "${SEED:-4}" \
      --workers "${WORKERS:-2}" --no-previews --out "$out/data" --modes success \
      --set 'cameras=[{name: exterior, width: 32, height: 32, position: [1.3, 0.55, 0.95], target: [0.38, 0.0, 0.18]}]' \
      --set 'scene.objects=[can, cup, lemon]' --set 'scene.containers=[plate]'
  fi
fi
/usr/bin/python3 "$root/experiments/steer/dmin_reference.py" "$out/data" --json "$out/dmin_reference.json" \
  | tee "$out/dmin_reference.md"
