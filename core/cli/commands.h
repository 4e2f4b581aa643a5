// The subcommands of `densereward`, each a function returning the process exit code:
// 0 success, 1 run-time failure, 2 usage or config error. main.cpp only parses arguments
// (CLI11 stays in that one translation unit: it is slow to compile).
#pragma once

#include <cstdint>
#include <string>

#include "core/dataset/swift_export.h"
#include "core/pipeline/generator.h"
#include "core/plugin_loader/plugin_registry.h"
#include "densereward/scorer.h"
#include "core/service/reward_service.h"
#include "core/training/training_data.h"
#include "densereward/reward_trainer.h"
#include <vector>

namespace densereward::cli {

struct GlobalOptions {
  std::vector<std::string> plugin_paths;  // --plugin-path, highest priority first
  std::vector<std::string> overrides;     // --set KEY=VALUE
};

int plugins_list(const GlobalOptions& g);
int plugins_describe(const GlobalOptions& g, const std::string& name);
int config_check(const GlobalOptions& g, const std::string& file);
int config_show(const GlobalOptions& g, const std::string& file);
// `shard`: "", "K/N", "mpi" or "slurm"; `resume`: a run directory to continue, or "".
int generate(const GlobalOptions& g, const std::string& file, GenerateOptions options, const std::string& shard,
             const std::string& resume);
// The shard a launcher gave this process: "K/N", or "mpi"/"slurm" read from the environment.
std::pair<int, int> parse_shard(const std::string& spec);
int inspect(const GlobalOptions& g, const std::string& dir);
// A worker process of `generate --isolation process`: serves attempts on fds 3 (in) and 4 (out).
int worker(const GlobalOptions& g, const std::string& file);
struct BenchOptions {
  int episodes_per_mode = 2;
  std::vector<int> workers{1, 2};
  int steps = 5000;   // physics steps timed alone
  int renders = 200;  // images timed alone
  bool previews = false;
  bool pin = true;  // run N workers on N cores (sched_setaffinity)
  std::string out_dir = "out/bench";
};
int bench(const GlobalOptions& g, const std::string& file, const BenchOptions& o);
int verify(const GlobalOptions& g, const std::string& dir);
int compare(const GlobalOptions& g, const std::vector<std::string>& runs, const std::string& out);
int merge(const GlobalOptions& g, const std::vector<std::string>& shards, const std::string& out, bool overwrite);

struct EvalCommandOptions {
  std::string camera = "exterior";
  std::string split = "all";
  std::uint64_t split_seed = 0;
  std::string out_dir;  // default: DATASET/eval_<scorer>
  int plots_per_mode = 3;
};
// One or more scorers on a dataset; with several, also one table of them all (eval_table.md).
int eval(const GlobalOptions& g, const std::string& dataset, const std::vector<std::string>& scorers,
         const EvalCommandOptions& o);
struct ShapeCommandOptions {
  std::string rule = "ppo";
  std::string camera = "exterior";
  std::string out;
  int chunk = 5;
  int max_steps = 100;
};
int shape(const GlobalOptions& g, const std::string& dataset, const std::string& scorer, const ShapeCommandOptions& o);
// The bearer token comes from `token_file` or $DENSEREWARD_SERVICE_TOKEN, never from an argument.
int serve(const GlobalOptions& g, const std::string& scorer, ServiceOptions options, const std::string& token_file);
int mpc(const GlobalOptions& g, const std::string& file, const std::vector<std::string>& scorers, const std::string& out_dir,
        bool videos);
// A scorer plugin by name with its keys from `--set scorer.KEY=VALUE`, checked like a config block.
// `together`: every scorer of the command; with more than one, each gets only the keys it declares.
PluginPtr<Scorer> make_scorer(const GlobalOptions& g, PluginRegistry& registry, const std::string& name,
                              const std::vector<std::string>& together = {});
int export_swift_command(const GlobalOptions& g, const std::string& dataset, const SwiftOptions& o,
                         const std::string& out);
int report(const GlobalOptions& g, const std::string& dataset, const std::vector<std::string>& eval_dirs,
           const std::string& out, int page_size);
// A trainer plugin by name with its keys from `--set trainer.KEY=VALUE` and `extra`.
PluginPtr<RewardTrainer> make_trainer(const GlobalOptions& g, PluginRegistry& registry, const std::string& name,
                                      const std::vector<Override>& extra);
struct TrainOutcome {
  TrainingDataSummary data;
  TrainingResult result;
  double peak_rss_mb = 0;
};
// Feeds `dataset` to the trainer and trains, with a progress bar on stderr (one line per epoch when
// `quiet`). SIGINT stops after the current batch (result.stopped). Throws RunError when training fails.
TrainOutcome train_model(RewardTrainer& trainer, const std::string& dataset, const TrainingSelection& selection,
                         const std::string& model, const std::string& checkpoints, bool resume, bool quiet);
// OUT.json beside a model: what it was trained on and how training went; read back by `ablate`.
void write_training_record(const std::string& path, const std::string& dataset, const std::string& trainer_name,
                           const RewardTrainer& trainer, const TrainOutcome& outcome);
TrainOutcome read_training_record(const std::string& path);
struct TrainCommandOptions {
  std::string out;
  std::string trainer = "learned_trainer";
  int history = -1;  // -1: the trainer's default
  int epochs = 0;    // 0: the trainer's default
  std::string checkpoints;  // default OUT.checkpoints
  bool resume = false;
  TrainingSelection selection;
};
int train(const GlobalOptions& g, const std::string& dataset, const TrainCommandOptions& o);
int export_model(const GlobalOptions& g, const std::string& model, const std::string& format, const std::string& trainer,
                 const std::string& out);
int ablate(const GlobalOptions& g, const std::string& file);
int scene_render(const GlobalOptions& g, const std::string& file, std::uint64_t seed,
                 const std::string& out_dir);

}  // namespace densereward::cli
