#!/usr/bin/env bash
# Does appearance randomisation help a reward model on appearances it has never seen? One
# resumable experiment (issue 22's transfer experiment):
#
#   1. two training sets of the same size, all six modes: plain scenes (configs/all_modes.yaml) and
#      randomised scenes (configs/randomized.yaml); three test sets: plain, randomised, and the held-out
#      appearance set (configs/randomized_heldout.yaml: objects, image textures and an exterior camera
#      pose neither training set has). Every set has its own run seed, so no two share a scene (`eval`
#      refuses a test set that shares one with a model's training set). Cameras at 96 px, the default
#      model's input size.
#   2. the learned model (the default architecture) trained on each training set with SEEDS trainer seeds;
#   3. every model evaluated on every test set: MAE (all frames) and VOC (success episodes);
#   4. OUT/transfer.md: the table, mean +- sd over the trainer seeds, and the randomised model's cost
#      in distribution (its MAE on plain scenes minus the plain model's).
#
# What is already in OUT is reused. It is a benchmark, not a test (about an hour on 2 cores).
# Usage: experiments/transfer/transfer_experiment.sh [OUT] (environment: TRAIN_PER_MODE, TEST_PER_MODE, SEEDS,
#        EPOCHS, EPOCH_SAMPLES, WORKERS, DENSEREWARD)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
source "$root/experiments/common/datasets.sh"
setup transfer "${1:-}"
dataset plain_train all_modes.yaml 2201 "$train_per_mode"
dataset randomized_train randomized.yaml 2202 "$train_per_mode"
dataset plain_test all_modes.yaml 2203 "$test_per_mode"
dataset randomized_test randomized.yaml 2204 "$test_per_mode"
dataset heldout_test randomized_heldout.yaml 2205 "$test_per_mode"

train_models plain randomized

for test in plain randomized heldout; do evaluate_models "${test}_test" "$test" plain randomized; done
/usr/bin/python3 "$root/experiments/transfer/transfer_summary.py" "$out" $seeds > "$out/transfer.md"
log "wrote $out/transfer.md"
cat "$out/transfer.md"
