#!/bin/bash
# A DenseReward dataset as a Slurm job array: each array task makes one shard (--shard slurm
# reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT), all writing under one shared directory.
# A task that dies is rerun with the same command plus --resume; it continues where it stopped.
# When every task is done, join the shards:
#   densereward merge "$OUT" --out "$OUT/merged"
#
#   sbatch --array=0-15 tools/cluster/generate_array.sbatch configs/all_modes.yaml /shared/dataset 26579
#SBATCH --job-name=densereward
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=12:00:00
#SBATCH --output=densereward-%A_%a.log
set -euo pipefail
config=$1 out=$2 episodes=${3:-26579}
shard_dir="$out/shard-$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))-of-$SLURM_ARRAY_TASK_COUNT"
resume=()
[ -f "$shard_dir/run.json" ] && resume=(--resume "$out")  # a requeued task continues its shard
exec densereward generate "$config" --episodes "$episodes" --workers "$SLURM_CPUS_PER_TASK" --no-previews \
  --shard slurm --out "$out" "${resume[@]}"
