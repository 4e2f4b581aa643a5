// The ablate workflow: the learned scorer's ablations from data the product generates.
//
// 1. Datasets: the training dataset (ablate.train_config, train_episodes_per_mode, seed) and one
//    test dataset per ablate.test_configs entry, all with ablate.test_seed, so every engine plays
//    the same scenes. A dataset already complete in OUT/data is reused, an interrupted one resumed.
// 2. Runs: the trainer (the config's trainer: block) on every training episode with each history
//    length of ablate.history, and with the default history on the success episodes only and on
//    as few episodes of every mode (the size-matched control).
//    A model already in OUT/models is reused, a run with checkpoints but no model resumed.
// 3. Evaluations: every run on the in-source test set, the default run and the baselines on every
//    test set; OUT/ablation.md and .json get the tables (ablation.h).
#pragma once

#include <functional>
#include <string>

#include "core/pipeline/generator.h"
#include "core/workflows/ablation.h"
#include "core/workflows/context.h"

namespace densereward {

// Runs the ablations of `config` (a YAML with an ablate: section and optionally a trainer: block),
// writing OUT/ablation.md and OUT/ablation.json. Throws RunError when stopped: the same call
// continues where it stopped.
Ablation ablate(Context& ctx, const std::string& config, const std::function<void(const Progress&)>& progress);

}  // namespace densereward
