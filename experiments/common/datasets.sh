# Shared by the experiments' scripts (experiments/common/README.md): the 96 px recipe of
# experiments/transfer, datasets made or resumed, and the learned model trained on them once per
# trainer seed. What is already in $out is reused.

# setup NAME [OUT]: the recipe's settings, each from the environment or its default (OUT, else
# out/NAME; TRAIN_PER_MODE 12, TEST_PER_MODE 4, SEEDS "0 1", EPOCHS 8, EPOCH_SAMPLES 6000, WORKERS 2,
# DENSEREWARD), OUT's folders, and `log`. $root must be set.
setup() {
  name=$1
  out=$(realpath -m "${2:-$root/out/$1}")
  cli=${DENSEREWARD:-$root/build/bin/densereward}
  train_per_mode=${TRAIN_PER_MODE:-12}
  test_per_mode=${TEST_PER_MODE:-4}
  seeds=${SEEDS:-"0 1"}
  epochs=${EPOCHS:-8}
  epoch_samples=${EPOCH_SAMPLES:-6000}
  workers=${WORKERS:-2}
  small=(--set cameras.0.width=96 --set cameras.0.height=96 --set cameras.1.width=96 --set cameras.1.height=96)
  mkdir -p "$out/data" "$out/models" "$out/eval"
  start=$(date +%s)
}
log() { echo "[$name $(( $(date +%s) - start )) s] $*" >&2; }

# generate_once DIR CONFIG ARGS...: the dataset in DIR kept when finished, resumed when a run was
# interrupted, else generated from CONFIG with ARGS (and $workers workers, no previews). $cli,
# $workers and `log` must be set.
generate_once() {
  local dir=$1 config=$2
  shift 2
  if [ -f "$dir/stats.json" ] && ! [ -d "$dir/pending" ]; then log "using $dir"; return; fi
  log "generating $dir"
  if [ -f "$dir/run.json" ]; then
    "$cli" generate "$config" --resume "$dir" --workers "$workers"
  else
    "$cli" generate "$config" "$@" --workers "$workers" --no-previews --out "$dir"
  fi
}

dataset() {  # NAME CONFIG SEED EPISODES_PER_MODE: the recipe's 96 px dataset
  generate_once "$out/data/$1" "$root/configs/$2" --episodes-per-mode "$4" --seed "$3" "${small[@]}"
}

train_models() {  # TRAIN... : $workers trainings at once, one thread each (the trainer's speed per thread is nearly flat on 2 cores)
  local pids=() train seed model
  for train in "$@"; do
    for seed in $seeds; do
      model=$out/models/${train}_s$seed.pt
      [ -f "$model" ] && continue
      log "training $train, trainer seed $seed"
      "$cli" train "$out/data/${train}_train" --out "$model" --split all --epochs "$epochs" \
        --set trainer.seed="$seed" --set trainer.threads=1 --set trainer.epoch_samples="$epoch_samples" \
        > "$out/models/${train}_s$seed.log" 2>&1 &
      pids+=($!)
      if [ "${#pids[@]}" -ge "$workers" ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
    done
  done
  for p in "${pids[@]}"; do wait "$p"; done
}

evaluate_models() {  # DATASET LABEL TRAIN...: every trainer seed's model of each TRAIN on $out/data/DATASET, into $out/eval/TRAIN_sSEED_on_LABEL (kept once done)
  local data=$1 label=$2 train seed dir
  shift 2
  for train in "$@"; do
    for seed in $seeds; do
      dir=$out/eval/${train}_s${seed}_on_$label
      [ -f "$dir/eval.json" ] && continue
      log "evaluating $train (seed $seed) on $label"
      "$cli" eval "$out/data/$data" --split all --scorer learned --set scorer.model="$out/models/${train}_s$seed.pt" \
        --out "$dir" --plots-per-mode 0 > "$dir.log" 2>&1
    done
  done
}
