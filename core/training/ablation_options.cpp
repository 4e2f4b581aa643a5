#include "core/training/ablation_options.h"

namespace densereward {

const OptionTable<AblateOptions>& ablate_table() {
  using O = AblateOptions;
  static const OptionTable<O> table =
      OptionTable<O>("ablate", "the learned scorer's ablations (`densereward ablate`; the paper's section 4.5)")
          .text("out", &O::out, "output directory: datasets, models, evaluations, tables")
          .text("train_config", &O::train_config, "pipeline config of the training dataset")
          .integer("train_episodes_per_mode", &O::train_episodes_per_mode, 1, 100000, "training episodes of every mode")
          .integer("seed", &O::seed, 0, {}, "generation seed of the training dataset")
          .texts("test_configs", &O::test_configs,
                 "pipeline configs of the test datasets, one per source; the first is in-source")
          .numbers("test_episodes_per_mode", &O::test_episodes_per_mode, 1, 100000,
                   "test episodes of every mode, per test config (the last repeats)")
          .texts("imported_tests", &O::imported_tests,
                 "dataset directories made elsewhere (`densereward label`: demos and their branches), each one "
                 "more test source, named by its episodes' source")
          .integer("test_seed", &O::test_seed, 0, {}, "generation seed of every test dataset (the same scenes on each engine)")
          .numbers("history", &O::history, 0, 3, "history lengths of the history ablation")
          .integer("default_history", &O::default_history, 0, 3, "history of the failure-data and cross-source runs")
          .numbers("trainer_seeds", &O::trainer_seeds, 0, 1e9,
                   "trainer seeds: every run is trained once per seed; the tables give mean +- sd")
          .integer("workers", &O::workers, 1, 1024, "generation workers")
          .text("camera", &O::camera, "camera the model sees")
          .text("scorer", &O::scorer, "scorer plugin that reads the trained models (its `model` key)")
          .texts("baselines", &O::baselines, "scorers in the eval table beside the learned one")
          .check([](const O& o) {
            if (o.test_configs.empty()) throw ConfigError("ablate.test_configs is empty; name at least the in-source config");
            if (o.test_episodes_per_mode.empty()) throw ConfigError("ablate.test_episodes_per_mode is empty");
            if (o.trainer_seeds.empty()) throw ConfigError("ablate.trainer_seeds is empty; name at least one trainer seed");
          });
  return table;
}

AblateOptions ablate_options(const Params& section) { return ablate_table().read(section); }

}  // namespace densereward
