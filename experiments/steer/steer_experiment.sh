#!/usr/bin/env bash
# Does a reward model trained on the product's data steer control? One resumable experiment:
#
#   1. a training set (configs/steer.yaml: the six modes and the exploration source) and a test set
#      of another run seed (the two share no scene; `eval` would refuse them otherwise);
#   2. candidate groups for the ranking loss: MPC (configs/mpc.yaml) with oracle_label and random
#      choosing, on scenes of another mpc.seed than the evaluation's (GROUP_EPISODES episodes per task
#      and row), every decision's 28 candidates recorded (`mpc --record-groups`);
#   3. the learned model, architecture v2 (the default), v2rank (v2 trained on the groups too),
#      v2dagger (v2 trained on those groups and on groups recorded with v2rank steering), v2daggerN
#      (DAgger round N: the groups of every earlier round and those recorded with round N-1's
#      model steering) and v1 (the control row), each trained with SEEDS trainer seeds; with
#      FINETUNE_EPOCHS set, a DAgger round fine-tunes the model that steered it (trainer.init) for
#      that many epochs at FINETUNE_LR instead of training from scratch; with ENSEMBLE set, one more
#      row per trainer seed, "ensemble", scores with those variants' models of the seed together
#      (scorer.ensemble: the mean of their rewards);
#   4. every model evaluated on the test set (MAE per mode, VOC, the label floor beside them);
#   5. MPC (configs/mpc.yaml) with every model, and the rows oracle_label, oracle_distance, random,
#      time_linear and ideal on the same seeds;
#   6. OUT/steer.md: the tables, mean +- sd over the trainer seeds.
#
# What is already in OUT is reused: a dataset is resumed, a finished model or evaluation kept, a
# training with checkpoints resumed. It is a benchmark, not a test: on 2 cores it takes hours (the
# README states the measured wall time).
# Run it from a copy of the tree that nobody edits meanwhile (e.g. `git worktree add`): bash reads a
# script as it runs, so an edit breaks the run in progress.
#
# Usage: experiments/steer/steer_experiment.sh [OUT] (environment: TRAIN_EPISODES, TEST_EPISODES, SEEDS,
#        ARCHS (variants: v2, v2rank, v2dagger, v2dagger2, ..., v1, v1rank; a DAgger round after the
#        variants it is steered by: v2rank before v2dagger, v2dagger before v2dagger2),
#        EPOCHS, EPOCH_SAMPLES, FINETUNE_EPOCHS (default: none, rounds train from scratch),
#        FINETUNE_LR (default 0.0003), ENSEMBLE (variants of ARCHS, e.g. "v2rank v2dagger"),
#        TRAIN_SET (KEY=VALUE words: `--set`s of the training set's generation only, e.g.
#        "modes.6.weight=12 modes.6.decoy_share=0.5"; the test set stays configs/steer.yaml's),
#        MPC_EPISODES, GROUP_EPISODES, WORKERS, DENSEREWARD)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$(realpath -m "${1:-$root/out/steer}")
cli=${DENSEREWARD:-$root/build/bin/densereward}
train_episodes=${TRAIN_EPISODES:-480}
test_episodes=${TEST_EPISODES:-120}
seeds=${SEEDS:-"0 1 2"}
archs=${ARCHS:-"v2 v2rank v2dagger v1"}
epochs=${EPOCHS:-8}
epoch_samples=${EPOCH_SAMPLES:-20000}
mpc_episodes=${MPC_EPISODES:-10}
group_episodes=${GROUP_EPISODES:-5}
finetune_epochs=${FINETUNE_EPOCHS:-}
finetune_lr=${FINETUNE_LR:-0.0003}
ensemble=${ENSEMBLE:-}
workers=${WORKERS:-2}
mkdir -p "$out/models" "$out/eval" "$out/mpc" "$out/groups"
start=$(date +%s)
log() { echo "[steer $(( $(date +%s) - start )) s] $*" >&2; }

dataset() {  # NAME SEED EPISODES
  local dir=$out/data/$1
  if [ -f "$dir/stats.json" ] && ! [ -d "$dir/pending" ]; then log "using $dir"; return; fi
  log "generating $dir"
  if [ -f "$dir/run.json" ]; then
    "$cli" generate "$root/configs/steer.yaml" --resume "$dir" --workers "$workers"
  else
    "$cli" generate "$root/configs/steer.yaml" --episodes "$3" --seed "$2" --workers "$workers" --no-previews --out "$dir" "${@:4}"
  fi
}
train_set=()
for kv in ${TRAIN_SET:-}; do train_set+=(--set "$kv"); done  # word-split: settings without spaces
dataset train 1 "$train_episodes" "${train_set[@]}"
dataset test 2 "$test_episodes"

# Candidate groups on scenes of mpc.seed 101 (the evaluation's is 1; `mpc` refuses a model trained
# on its own scenes). A file is written whole or not kept.
groups=$out/groups/train.h5
if [[ " $archs " == *rank* || " $archs " == *dagger* ]] && ! [ -f "$groups" ]; then
  log "recording candidate groups"
  "$cli" mpc "$root/configs/mpc.yaml" --scorer oracle_label --scorer random --record-groups "$groups.tmp" \
    --out "$out/groups/mpc" --no-videos --set mpc.seed=101 --set mpc.episodes="$group_episodes" \
    --set mpc.workers="$workers" > /dev/null
  mv "$groups.tmp" "$groups"
fi

# A DAgger round: a model of a seed steers MPC on scenes of their own mpc.seed (round 1: 102, round
# 2: 103, ...; neither the models' training scenes nor the evaluation's) and every decision's
# candidates, from the states it reached itself, are recorded. Round 1 (v2dagger) is steered by
# v2rank, round N by round N-1's model, and trains on the groups of every round up to its own beside
# the first ones.
dagger_groups() {  # MODEL_NAME MPC_SEED: the groups recorded with that model steering
  local file=$out/groups/dagger_$1.h5
  if ! [ -f "$file" ]; then
    log "recording candidate groups with $1 steering"
    "$cli" mpc "$root/configs/mpc.yaml" --scorer learned --set scorer.model="$out/models/$1.pt" \
      --record-groups "$file.tmp" --out "$out/groups/mpc_$1" --no-videos --set mpc.seed="$2" \
      --set mpc.episodes="$group_episodes" --set mpc.workers="$workers" > /dev/null
    mv "$file.tmp" "$file"
  fi
  echo "$file"
}

models=()
declare -A scoring  # a row's scorer settings: its model file, and an ensemble's other members
steering() {  # ARCH ROUND: the variant whose model steers DAgger round ROUND
  case $2 in 1) echo "$1rank" ;; 2) echo "$1dagger" ;; *) echo "$1dagger$(($2 - 1))" ;; esac
}
for variant in $archs; do
  [[ $variant =~ ^(v[0-9]+)(rank|dagger([0-9]*))?$ ]] ||
    { echo "ARCHS: unknown variant '$variant' (v2, v2rank, v2dagger, v2dagger2, ..., v1, v1rank)" >&2; exit 2; }
  arch=${BASH_REMATCH[1]}
  round=0
  [[ ${BASH_REMATCH[2]} == dagger* ]] && round=${BASH_REMATCH[3]:-1}
  for seed in $seeds; do
    extra=()
    [[ $variant == *rank ]] && extra=(--groups "$groups")
    if (( round > 0 )); then
      extra=(--groups "$groups")
      for ((k = 1; k <= round; k++)); do
        by=$(steering "$arch" "$k")_seed$seed
        [ -f "$out/models/$by.pt.json" ] ||
          { echo "$variant needs $by first (list it before $variant in ARCHS)" >&2; exit 2; }
        own=$(dagger_groups "$by" $((101 + k)))  # a plain assignment: set -e sees a failed recording
        extra+=(--groups "$own")
      done
    fi
    variant_epochs=$epochs
    if (( round > 0 )) && [ -n "$finetune_epochs" ]; then  # fine-tune the model that steered this round
      variant_epochs=$finetune_epochs
      extra+=(--set trainer.init="$out/models/$by.pt" --set trainer.learning_rate="$finetune_lr")
    fi
    name=${variant}_seed$seed
    model=$out/models/$name.pt
    models+=("$name")
    scoring[$name]="--set scorer.model=$model"
    if [ -f "$model" ] && [ -f "$model.json" ]; then log "using $model"; continue; fi
    resume=()
    [ -d "$model.checkpoints" ] && ls "$model.checkpoints"/epoch_*.pt > /dev/null 2>&1 && resume=(--resume)
    log "training $name"
    "$cli" train "$out/data/train" --out "$model" --split all --epochs "$variant_epochs" "${resume[@]}" \
      --set trainer.arch="$arch" --set trainer.seed="$seed" --set trainer.threads="$(nproc)" \
      --set trainer.epoch_samples="$epoch_samples" "${extra[@]}"
  done
done

if [ -n "$ensemble" ]; then
  for seed in $seeds; do
    members=()
    for variant in $ensemble; do
      [[ " $archs " == *" $variant "* ]] || { echo "ENSEMBLE: '$variant' is not one of ARCHS ($archs)" >&2; exit 2; }
      members+=("$out/models/${variant}_seed$seed.pt")
    done
    rest=$(IFS=,; echo "${members[*]:1}")
    models+=("ensemble_seed$seed")
    scoring[ensemble_seed$seed]="--set scorer.model=${members[0]} --set scorer.ensemble=[$rest]"
  done
fi

for name in "${models[@]}"; do
  dir=$out/eval/$name
  if [ -f "$dir/eval.json" ]; then continue; fi
  log "evaluating $name"
  # shellcheck disable=SC2086  # the settings are words without spaces (paths of OUT)
  "$cli" eval "$out/data/test" --scorer learned ${scoring[$name]} --out "$dir" --plots-per-mode 0 > /dev/null
done
for base in time_linear constant; do
  [ -f "$out/eval/$base/eval.json" ] || "$cli" eval "$out/data/test" --scorer $base --out "$out/eval/$base" --plots-per-mode 0 > /dev/null
done

for name in "${models[@]}"; do
  dir=$out/mpc/$name
  if [ -f "$dir/mpc.json" ]; then continue; fi
  log "MPC: $name"
  # shellcheck disable=SC2086
  "$cli" mpc "$root/configs/mpc.yaml" --scorer learned ${scoring[$name]} --out "$dir" \
    --no-videos --set mpc.episodes="$mpc_episodes" > /dev/null
done
# The rows without a model last: the learned rows' figures come first in a long run.
mpc_rows=(oracle_label oracle_distance random time_linear ideal)
if ! [ -f "$out/mpc/baselines/mpc.json" ]; then
  log "MPC: the built-in and baseline rows"
  args=()
  for r in "${mpc_rows[@]}"; do args+=(--scorer "$r"); done
  "$cli" mpc "$root/configs/mpc.yaml" "${args[@]}" --out "$out/mpc/baselines" --no-videos \
    --set mpc.episodes="$mpc_episodes" > /dev/null
fi

/usr/bin/python3 "$root/experiments/steer/steer_summary.py" "$out" "${models[@]}" > "$out/steer.md"
log "wrote $out/steer.md"
cat "$out/steer.md"
