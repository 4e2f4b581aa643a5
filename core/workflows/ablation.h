// The learned scorer's ablations in the paper's table shapes (its section 4.5): training with and
// without failure episodes, 0..3 history frames, and (beyond the paper) cross-source: a model
// trained on one engine's episodes tested on another's, next to the in-source number, together
// with the learned scorer's evaluation against the oracle and the baselines per mode and source.
// The ablate workflow (ablate.h) fills an Ablation; this file writes its tables.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/evaluation/evaluator.h"
#include "core/training/training_data.h"
#include "densereward/reward_trainer.h"

namespace densereward {

struct AblationRun {
  std::string name;  // e.g. "h2", "h2_success_only"
  int history = 2;
  bool failures = true;  // trained with the failure modes' episodes
  int per_mode = 0;      // episodes per mode it was limited to (0: all): the size-matched control
  std::uint64_t seed = 0;  // the trainer's: the tables give mean +- sd over the seeds of a run
  TrainingDataSummary data;
  TrainingResult training;
  double peak_rss_mb = 0;
  std::map<std::string, EvalReport> tests;  // by test source
};

struct Ablation {
  std::string out_dir;  // where ablation.md, ablation.json, models/ and eval/ were written
  std::string train_dataset, train_source;
  std::vector<std::string> test_sources;  // the first is the in-source one
  std::map<std::string, std::string> test_datasets;  // by source
  std::uint64_t test_seed = 0;
  int default_history = 2;
  std::vector<AblationRun> runs;
  // Scorers that need no training, by scorer then test source.
  std::map<std::string, std::map<std::string, EvalReport>> baselines;
};

// The MAE of a run on a test source ("all" modes, or one mode); -1 when absent.
double ablation_mae(const AblationRun& run, const std::string& source, const std::string& mode = "all");

std::string ablation_markdown(const Ablation& a);
std::string ablation_json(const Ablation& a);

}  // namespace densereward
