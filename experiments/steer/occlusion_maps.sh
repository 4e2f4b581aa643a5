#!/usr/bin/env bash
# Where a learned model's score rests (the colour-cue question of experiments/steer/README.md): MPC
# steered by the model on TASK (default cup) records every decision's 28 candidates with where their
# frames show the object and the container (`mpc --record-groups`); `explain` draws the occlusion
# maps of the groups at the steps STEPS (default "2 5 8") of every episode; occlusion_stats.py counts
# how often the strongest patches fall on the cup and on the plate (OUT/occlusion.md and .json).
# What is already in OUT is reused (the recording, the maps).
#
# Usage: experiments/steer/occlusion_maps.sh OUT MPC_SEED EPISODES SCORER_SETTING...
#        e.g. occlusion_maps.sh out/occ 20261225 20 --set scorer.model=out/steer/models/v2dagger4_seed0.pt
#        (environment: DENSEREWARD, STEPS, TASK)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cli=${DENSEREWARD:-$root/build/bin/densereward}
[ $# -ge 3 ] || { sed -n 2,11p "$0" >&2; exit 2; }
out=$1 seed=$2 episodes=$3
shift 3
steps=${STEPS:-"2 5 8"} task=${TASK:-cup}
mkdir -p "$out"
groups=$out/groups.h5
if ! [ -f "$groups" ]; then  # written whole or not kept
  "$cli" mpc "$root/configs/mpc.yaml" --scorer learned "$@" --record-groups "$groups.tmp" --out "$out/mpc" \
    --no-videos --set mpc.seed="$seed" --set mpc.episodes="$episodes" --set "mpc.tasks=[$task]" > "$out/mpc.log"
  mv "$groups.tmp" "$groups"
fi
"$cli" explain "$groups" --out "$out/explain" > /dev/null
picked=()
while IFS=, read -r group _ _ _ step _; do
  [[ " $steps " == *" $step "* ]] && ! [ -f "$out/explain/group_$group.json" ] && picked+=(--group "$group")
done < <(tail -n +2 "$out/explain/groups.csv")
if [ ${#picked[@]} -gt 0 ]; then
  "$cli" explain "$groups" "${picked[@]}" --scorer learned "$@" --out "$out/explain" > "$out/explain.log"
fi
/usr/bin/python3 "$root/experiments/steer/occlusion_stats.py" "$out/explain" --json "$out/occlusion.json" > "$out/occlusion.md"
cat "$out/occlusion.md"
