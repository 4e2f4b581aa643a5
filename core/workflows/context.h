// The workflows: what the product does, as functions that throw (ConfigError for what the user
// can fix, RunError for what went wrong while running) and that both fronts call, the
// `densereward` CLI (core/cli/) and the Python bindings. Each workflow has a file of its own:
//   generate.h   a pipeline config -> a dataset directory (and `worker`, its process side)
//   train.h      a dataset -> a reward model and its training record
//   evaluate.h   scorers on a dataset -> MAE/VOC tables, per-episode files and plots
//   ablate.h     the learned scorer's ablations, generating and training what is missing
//   export.h     a dataset as ms-swift JSONL; a trained model as ONNX
//   check.h      a config validated as generate would use it
//   rl.h         the RL environment of a config, with its plugins
//   mpc.h        MPC with scorers on identical scenes: the Table 2 shape, logs, videos, groups
//   explain.h    what a recording of MPC's candidates shows about a scorer (occlusion maps)
//   bench.h      the benchmarks: engine and renderer alone, the pipeline, MPC, RL, the library
//
// A Context is what every workflow starts from: where plugins are found, the `--set` overrides,
// and the program that serves worker processes. Its registry is made on first use and kept.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "densereward/reward_trainer.h"
#include "densereward/scorer.h"

namespace densereward {

// Lines a long workflow reports as it goes ("mpc: cup episode 3: d_min 0.08 m"); the CLI prints
// them on stderr. May be empty.
using Log = std::function<void(const std::string&)>;

class Context {
 public:
  // `plugin_paths`: searched first, in order; `overrides`: KEY=VALUE texts (ConfigError when one
  // is not of that form).
  Context(std::vector<std::string> plugin_paths, std::vector<std::string> overrides);

  [[nodiscard]] const std::vector<std::string>& plugin_paths() const { return plugin_paths_; }
  [[nodiscard]] const std::vector<std::string>& override_texts() const { return override_texts_; }
  [[nodiscard]] const std::vector<Override>& overrides() const { return overrides_; }
  PluginRegistry& registry();

  // A pipeline config with this context's overrides applied; throws ConfigError naming file:line.
  PipelineConfig load(const std::string& file);
  // The same search path and registry (made now if it was not yet), other overrides (a workflow
  // that loads configs of its own).
  [[nodiscard]] Context with_overrides(std::vector<std::string> overrides);

  // A scorer by name, its `scorer.KEY` overrides checked like a config block's keys. `together`:
  // every scorer of the command; with more than one, each gets only the keys it declares (a key
  // none declares is an error).
  PluginPtr<Scorer> make_scorer(const std::string& name, const std::vector<std::string>& together = {});
  // A trainer by name with its `trainer.KEY` overrides and `extra` ones after them; `params`, when
  // given, receives the parameters it was made with.
  PluginPtr<RewardTrainer> make_trainer(const std::string& name, const std::vector<Override>& extra = {},
                                        Params* params = nullptr);

  // Set before the registry is first used: load plugin libraries by their file names first
  // (PluginRegistry::set_named_first; the Python front, whose process may hold pip's torch).
  bool named_first = false;

  // The executable that serves `worker CONFIG` (the CLI sets its own); empty: no worker processes.
  std::string worker_executable;
  // Set by the front (e.g. on SIGINT): long workflows finish what is in flight, keep it, and end.
  const std::atomic<bool>* stop = nullptr;

 private:
  std::vector<std::string> plugin_paths_;
  std::vector<std::string> override_texts_;
  std::vector<Override> overrides_;
  std::shared_ptr<PluginRegistry> registry_;
};

}  // namespace densereward
