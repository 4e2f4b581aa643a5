// The `ablate:` section: what `densereward ablate` generates, trains and evaluates (the learned
// scorer's ablations, core/workflows/ablate.h). The struct's initialisers are the section's
// defaults; its table (core/common/option_table.h) declares the keys from them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/option_table.h"
#include "densereward/params.h"

namespace densereward {

struct AblateOptions {
  std::string out = "out/ablate";                  // datasets, models, evaluations, tables
  std::string train_config = "all_modes.yaml";     // pipeline config of the training dataset
  int train_episodes_per_mode = 20;
  std::uint64_t seed = 1;                          // generation seed of the training dataset
  // Pipeline configs of the test datasets, one per source; the first is in-source.
  std::vector<std::string> test_configs{"all_modes.yaml", "bullet.yaml", "simbody.yaml"};
  std::vector<double> test_episodes_per_mode{4, 4, 2};  // per test config (the last repeats)
  // Datasets made elsewhere, each one more test source named by its episodes' source: demos
  // recorded by others and their branches (`densereward label`), beside the engines' test sets.
  std::vector<std::string> imported_tests;
  std::uint64_t test_seed = 100001;                // of every test dataset: the same scenes on each engine
  std::vector<double> history{0, 1, 2, 3};         // history lengths of the history ablation
  int default_history = 2;                         // of the failure-data and cross-source runs
  std::vector<double> trainer_seeds{0, 1, 2};      // every run trained once per seed
  int workers = 2;                                 // generation workers
  std::string camera = "exterior";                 // the camera the model sees
  std::string scorer = "learned";                  // reads the trained models (its `model` key)
  std::vector<std::string> baselines{"oracle", "time_linear", "constant"};
};

// The section's table: its keys (types, defaults from AblateOptions{}, ranges, docs), reader and JSON.
const OptionTable<AblateOptions>& ablate_table();
// Reads a checked `ablate:` section; ConfigError for an empty list of test configs, counts or seeds.
AblateOptions ablate_options(const Params& section);

}  // namespace densereward
