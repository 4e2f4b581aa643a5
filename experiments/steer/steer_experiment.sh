#!/usr/bin/env bash
# Does a reward model trained on the product's data steer control? One resumable experiment, on
# the scene sets experiments/steer/protocol.json declares (PROTOCOL; checked disjoint first):
#
#   1. a training set (configs/steer.yaml: the six modes and the exploration source) and a
#      validation set, each of its declared run seed (no scene shared; `eval` would refuse them);
#   2. candidate groups for the ranking loss: MPC (configs/mpc.yaml) with oracle_label and random
#      choosing, on the scenes of the protocol's first training mpc.seed (GROUP_EPISODES episodes
#      per task and row), every decision's 28 candidates recorded (`mpc --record-groups`);
#   3. the learned model, architecture v2 (the default), v2rank (v2 trained on the groups too),
#      v2dagger (v2 trained on those groups and on groups recorded with v2rank steering), v2daggerN
#      (DAgger round N: the groups of every earlier round and those recorded with round N-1's
#      model steering) and v1 (the control row), each trained with SEEDS trainer seeds; with
#      FINETUNE_EPOCHS set, a DAgger round fine-tunes the model that steered it (trainer.init) for
#      that many epochs at FINETUNE_LR instead of training from scratch; with ENSEMBLE set, one more
#      row per trainer seed, "ensemble", scores with those variants' models of the seed together
#      (scorer.ensemble: the mean of their rewards);
#   4. every model evaluated on the validation set (MAE per mode, VOC, the kNN reference beside);
#   5. MPC (configs/mpc.yaml) with every model, and the rows oracle_label, random, constant and
#      ideal, on every validation mpc.seed;
#   6. OUT/steer.md: the tables, mean +- sd over the trainer seeds, and the variant the protocol's
#      selection rule picks (steer_summary.py --select);
#   7. with TEST=1, that variant alone on the test set, once per recipe digest (the recipe's
#      settings and configs; experiments/common/protocol.py guard, the ledger LEDGER, default
#      experiments/steer/test_ledger.jsonl, which is committed): MPC on the test mpc.seed beside
#      random, constant, oracle_label and ideal on the same scenes, with paired intervals
#      (mpc_scenes.py), the cup task again with the cup drawn red and with jittered colours (the
#      colour cue), and the evaluation on the test dataset: OUT/test/test.md. A second look at
#      the test set for one digest is refused unless FORCE=REASON, which the ledger records; and
#      where the first trainer seed's model looks on OCCLUSION_EPISODES (default 20) of the test
#      scenes' cup episodes (occlusion_maps.sh: OUT/test/occlusion/occlusion.md).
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
#        MPC_EPISODES (default: the protocol's validation.mpc_episodes), GROUP_EPISODES, WORKERS, OCCLUSION_EPISODES,
#        DENSEREWARD, PROTOCOL, TEST, FORCE, LEDGER)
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
protocol=${PROTOCOL:-$root/experiments/steer/protocol.json}
ledger=${LEDGER:-$root/experiments/steer/test_ledger.jsonl}
proto() { /usr/bin/python3 "$root/experiments/common/protocol.py" "$@"; }
proto check "$protocol" >&2
mpc_episodes=${MPC_EPISODES:-$(proto get "$protocol" validation.mpc_episodes)}
validation_mpc_seeds=$(proto get "$protocol" validation.mpc_seeds)
group_episodes=${GROUP_EPISODES:-5}
finetune_epochs=${FINETUNE_EPOCHS:-}
finetune_lr=${FINETUNE_LR:-0.0003}
ensemble=${ENSEMBLE:-}
workers=${WORKERS:-2}
mkdir -p "$out/models" "$out/eval" "$out/mpc" "$out/groups"
# shellcheck source=../common/datasets.sh
source "$root/experiments/common/datasets.sh"  # generate_once (its recipe's own functions are not used here)
start=$(date +%s)
log() { echo "[steer $(( $(date +%s) - start )) s] $*" >&2; }

dataset() {  # NAME SEED EPISODES [GENERATE ARGS...]: configs/steer.yaml's 224 px episodes
  generate_once "$out/data/$1" "$root/configs/steer.yaml" --episodes "$3" --seed "$2" "${@:4}"
}
train_set=()
for kv in ${TRAIN_SET:-}; do train_set+=(--set "$kv"); done  # word-split: settings without spaces
dataset train "$(proto get "$protocol" training.data_seeds 0)" "$train_episodes" "${train_set[@]}"
dataset validation "$(proto get "$protocol" validation.data_seeds 0)" "$test_episodes"

# Candidate groups on the scenes of the first training mpc.seed (`mpc` refuses a model trained on
# the scenes it plays, and the protocol keeps them apart from the validation and test sets). A
# file is written whole or not kept.
groups=$out/groups/train.h5
if [[ " $archs " == *rank* || " $archs " == *dagger* ]] && ! [ -f "$groups" ]; then
  log "recording candidate groups"
  "$cli" mpc "$root/configs/mpc.yaml" --scorer oracle_label --scorer random --record-groups "$groups.tmp" \
    --out "$out/groups/mpc" --no-videos --set mpc.seed="$(proto get "$protocol" training.mpc_seeds 0)" \
    --set mpc.episodes="$group_episodes" \
    --set mpc.workers="$workers" > /dev/null
  mv "$groups.tmp" "$groups"
fi

# A DAgger round: a model of a seed steers MPC on scenes of their own mpc.seed (round k: the
# protocol's training mpc_seeds[k]; neither validation nor test scenes) and every decision's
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
        round_seed=$(proto get "$protocol" training.mpc_seeds "$k")  # refused past the declared seeds
        own=$(dagger_groups "$by" "$round_seed")  # a plain assignment: set -e sees a failed recording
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
  "$cli" eval "$out/data/validation" --scorer learned ${scoring[$name]} --out "$dir" --plots-per-mode 0 > /dev/null
done
for base in time_linear constant; do
  [ -f "$out/eval/$base/eval.json" ] ||
    "$cli" eval "$out/data/validation" --scorer $base --out "$out/eval/$base" --plots-per-mode 0 > /dev/null
done

# MPC: every model, then the rows without a model (the learned rows' figures come first in a long
# run), on the scenes of SEED, EPISODES per task, into DIR/NAME (mpc.json there: done).
mpc_rows=(oracle_label random constant ideal)
mpc_extra=()  # more settings of every run_mpc run
run_mpc() {  # DIR SEED EPISODES NAME...
  local dir=$1 mpc_seed=$2 episodes=$3 name
  shift 3
  for name in "$@"; do
    [ -f "$dir/$name/mpc.json" ] && continue
    log "MPC on mpc.seed $mpc_seed: $name"
    # shellcheck disable=SC2086  # the settings are words without spaces (paths of OUT)
    "$cli" mpc "$root/configs/mpc.yaml" --scorer learned ${scoring[$name]} --out "$dir/$name" \
      --no-videos --set mpc.seed="$mpc_seed" --set mpc.episodes="$episodes" "${mpc_extra[@]}" > /dev/null
  done
  if ! [ -f "$dir/baselines/mpc.json" ]; then
    log "MPC on mpc.seed $mpc_seed: the rows without a model"
    local args=() r
    for r in "${mpc_rows[@]}"; do args+=(--scorer "$r"); done
    "$cli" mpc "$root/configs/mpc.yaml" "${args[@]}" --out "$dir/baselines" --no-videos \
      --set mpc.seed="$mpc_seed" --set mpc.episodes="$episodes" "${mpc_extra[@]}" > /dev/null
  fi
}
for s in $validation_mpc_seeds; do run_mpc "$out/mpc/seed$s" "$s" "$mpc_episodes" "${models[@]}"; done

summary=$root/experiments/steer/steer_summary.py
/usr/bin/python3 "$summary" "$out" "${models[@]}" > "$out/steer.md"
log "wrote $out/steer.md"
cat "$out/steer.md"
[ "${TEST:-0}" = 1 ] || exit 0

# The test set, touched once per recipe: the variant the selection rule picks on the validation
# scenes, its models of every trainer seed, on the protocol's test scenes.
final=$(/usr/bin/python3 "$summary" "$out" "${models[@]}" --select)
settings=("variant=$final" "SEEDS=$seeds" "TRAIN_EPISODES=$train_episodes" "TRAIN_SET=${TRAIN_SET:-}"
          "EPOCHS=$epochs" "EPOCH_SAMPLES=$epoch_samples" "GROUP_EPISODES=$group_episodes"
          "FINETUNE_EPOCHS=$finetune_epochs" "FINETUNE_LR=$finetune_lr" "ENSEMBLE=$ensemble")
recipe="${settings[*]}"
digest=$(proto digest "$protocol" --file "$root/configs/steer.yaml" "$root/configs/mpc.yaml" --setting "${settings[@]}")
test_dir=$out/test
mkdir -p "$test_dir"
if [ "$(cat "$test_dir/digest" 2> /dev/null)" != "$digest" ]; then  # not a resumed test run of this recipe
  force=()
  [ -n "${FORCE:-}" ] && force=(--force "$FORCE")
  proto guard "$ledger" "$digest" --recipe "$recipe" "${force[@]}" >&2
  echo "$digest" > "$test_dir/digest"
fi
log "the test set: $final (recipe $digest)"
finals=()
for name in "${models[@]}"; do [[ $name == "${final}_seed"* ]] && finals+=("$name"); done
dataset final_test "$(proto get "$protocol" test.data_seeds 0)" "$(proto get "$protocol" test.data_episodes)"
for name in "${finals[@]}" constant; do
  [ -f "$test_dir/eval/$name/eval.json" ] && continue
  if [ "$name" = constant ]; then set -- --scorer constant; else set -- --scorer learned ${scoring[$name]}; fi
  "$cli" eval "$out/data/final_test" "$@" --out "$test_dir/eval/$name" --plots-per-mode 0 > /dev/null
done
test_seed=$(proto get "$protocol" test.mpc_seeds 0)
test_episodes=$(proto get "$protocol" test.mpc_episodes)
run_mpc "$test_dir/mpc" "$test_seed" "$test_episodes" "${finals[@]}"
# The colour cue (the cup, the plate and the robot's paint are all near white): the cup task again
# on the test scenes with the cup drawn red, and with the scene's and the robot's colours jittered
# as configs/randomized.yaml jitters them.
mpc_extra=(--set 'mpc.tasks=[cup]' --set 'appearance.object_rgba=[0.85, 0.15, 0.1, 1]')
run_mpc "$test_dir/mpc_red_cup" "$test_seed" "$test_episodes" "${finals[@]}"
mpc_extra=(--set 'mpc.tasks=[cup]' --set appearance.color_jitter=0.2 --set appearance.robot_color_jitter=0.25)
run_mpc "$test_dir/mpc_jittered" "$test_seed" "$test_episodes" "${finals[@]}"
mpc_extra=()
# What the first trainer seed's model looks at on the test scenes' cup episodes: how often the
# strongest occlusion patches fall on the cup and on the plate (OUT/test/occlusion/occlusion.md).
# shellcheck disable=SC2086  # the settings are words without spaces (paths of OUT)
bash "$root/experiments/steer/occlusion_maps.sh" "$test_dir/occlusion" "$test_seed" "${OCCLUSION_EPISODES:-20}" \
  ${scoring[${finals[0]}]} > /dev/null
runs=()
for s in $validation_mpc_seeds; do runs+=("validation=$out/mpc/seed$s/baselines/mpc.json"); done
proto check "$protocol" --runs "${runs[@]}" "test=$test_dir/mpc/baselines/mpc.json" >&2
/usr/bin/python3 "$summary" "$out" "${finals[@]}" --test "$test_dir" > "$test_dir/test.md"
log "wrote $test_dir/test.md"
cat "$test_dir/test.md"
