#!/usr/bin/env bash
# Does a reward model trained on the product's own scenes hold on demonstrations someone else
# recorded, and on the physical failures branched from them? One resumable experiment (issue 43's
# evaluation per source):
#
#   1. two training sets of the product's own scenes, all six modes, 12 episodes each: plain
#      (configs/all_modes.yaml) and randomised (configs/randomized.yaml); an in-source test set of 4
#      episodes per mode (configs/all_modes.yaml, its own run seed). Cameras at 96 px.
#   2. the imported test sets: robosuite's Lift and PickPlaceCan, 20 demonstrations each, recorded by
#      robosuite 1.5.2 itself (tests/integration/demos/record_robosuite_demos.sh, cached), labelled by
#      `densereward label` with both cameras at 96 px; every PickPlaceCan demo also branched into
#      miss, collision, smooth and recover (`--branch`, 3 seeds at most per mode) on MuJoCo.
#   3. the learned model (the default architecture, both cameras, H = 2) trained on each training
#      set with SEEDS trainer seeds; every model evaluated on every test set (`densereward eval`).
#   4. OUT/robosuite.md (robosuite_summary.py): MAE over every frame with a 95% bootstrap interval over
#      episodes, per test set and per mode of the branched set, and VOC over the success episodes;
#      beside the models, a constant 0.2 (the `constant` scorer), what knowing nothing scores.
#
# No choice is made on these test sets: the recipe is experiments/transfer's, fixed before. What is
# already in OUT is reused. It is a benchmark, not a test (about 45 minutes on 2 cores).
# Usage: experiments/robosuite/robosuite_experiment.sh [OUT] (environment: TRAIN_PER_MODE, TEST_PER_MODE,
#        SEEDS, EPOCHS, EPOCH_SAMPLES, WORKERS, DENSEREWARD)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
source "$root/experiments/common/datasets.sh"
setup robosuite "${1:-}"
dataset plain_train all_modes.yaml 2301 "$train_per_mode"
dataset randomized_train randomized.yaml 2302 "$train_per_mode"
dataset plain_test all_modes.yaml 2303 "$test_per_mode"

# The demonstrations robosuite recorded (the test suite's, made once per machine) and their labels.
bash "$root/tests/integration/demos/record_robosuite_demos.sh" "$root" "$out/data/demos.txt"
demos=$(cat "$out/data/demos.txt")
if ! [ -f "$out/data/robosuite_lift/stats.json" ]; then
  log "labelling robosuite's Lift demos"
  "$cli" label "$demos/lift/demo.hdf5" --out "$out/data/robosuite_lift" --overwrite "${small[@]}" \
    > "$out/data/robosuite_lift.log" 2>&1
fi
if ! [ -f "$out/data/robosuite_pickplacecan/stats.json" ]; then
  log "labelling and branching robosuite's PickPlaceCan demos"
  "$cli" label "$demos/pickplacecan/demo.hdf5" --out "$out/data/robosuite_pickplacecan" --overwrite "${small[@]}" \
    --branch miss,collision,smooth,recover --branch-tries 3 > "$out/data/robosuite_pickplacecan.log" 2>&1
fi

train_models plain randomized

for test in plain_test robosuite_lift robosuite_pickplacecan; do evaluate_models "$test" "$test" plain randomized; done
# The floor of knowing nothing: a constant 0.2 (about the share Reach and touch earn).
for test in plain_test robosuite_lift robosuite_pickplacecan; do
  dir=$out/eval/constant_on_$test
  [ -f "$dir/eval.json" ] && continue
  "$cli" eval "$out/data/$test" --split all --scorer constant --set scorer.value=0.2 --out "$dir" --plots-per-mode 0 \
    > "$dir.log" 2>&1
done
/usr/bin/python3 "$root/experiments/robosuite/robosuite_summary.py" "$out" $seeds > "$out/robosuite.md"
log "wrote $out/robosuite.md"
cat "$out/robosuite.md"
