// The train workflow: a dataset's episodes (the train side of its split, or all of them) fed to a
// trainer plugin, trained with checkpoints after every epoch, and the model written with a
// training record beside it (MODEL.json: what it was trained on and how training went).
#pragma once

#include <string>

#include <optional>

#include "core/dataset/scene_overlap.h"
#include "core/training/training_data.h"
#include "core/workflows/context.h"
#include "densereward/reward_trainer.h"

namespace densereward {

struct TrainOutcome {
  std::string dataset;  // trained on (read back from a training record; empty when unknown)
  TrainingDataSummary data;
  TrainingResult result;  // result.stopped: the context's stop flag ended training after a batch
  std::vector<std::string> groups;  // candidate-group files trained on
  std::string init;                 // the model training started from (a trainer's `init`), or empty
  double peak_rss_mb = 0;
};

struct TrainRequest {
  std::string dataset;
  std::string out;                       // the model file; OUT.json gets the training record
  std::string trainer = "learned_trainer";
  int history = -1;                      // -1: the trainer's default (trainer.history)
  int epochs = 0;                        // 0: the trainer's default (trainer.epochs)
  std::string checkpoints;               // default OUT.checkpoints
  bool resume = false;                   // continue from the last checkpoint
  TrainingSelection selection;
};

// Trains and, unless stopped, writes OUT and OUT.json. Throws ConfigError / RunError.
TrainOutcome train(Context& ctx, const TrainRequest& request);

// Feeds `dataset` to the trainer and trains, with progress on stderr (a bar on a terminal, one line
// per epoch otherwise or when `quiet`). Throws RunError when training fails.
TrainOutcome train_model(Context& ctx, RewardTrainer& trainer, const std::string& dataset,
                         const TrainingSelection& selection, const std::string& model, const std::string& checkpoints,
                         bool resume, bool quiet);

// A trainer that fine-tunes names the model it starts from in a string parameter `init` (the
// convention of the learned trainer). That model's training scenes are the new model's too: they
// join `outcome.data.seeds` from its record, so `eval` and `mpc` still refuse them. A start model
// without a record is named on stderr (its scenes cannot be checked).
void inherit_start_model(const Params& trainer_params, TrainOutcome& outcome);

// OUT.json beside a model; read back by `ablate` to reuse a model.
void write_training_record(const std::string& path, const std::string& dataset, const std::string& trainer_name,
                           const RewardTrainer& trainer, const TrainOutcome& outcome);
TrainOutcome read_training_record(const std::string& path);

// The scenes a model was trained on, from MODEL.json beside `model` (nullopt when there is no
// record, or one written before seeds were kept), for refuse_shared_scenes.
std::optional<SceneSet> training_scenes(const std::string& model);
// refuse_shared_scenes for every model the run's `--set scorer.model=FILE` and
// `--set scorer.ensemble=[FILE, ...]` name, against the scenes it will score (`eval`, `mpc`).
// Throws ConfigError for an ensemble value that is not a list of files.
void refuse_models_trained_on(const Context& ctx, const SceneSet& scenes);

}  // namespace densereward
