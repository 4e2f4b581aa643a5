// `densereward ablate CONFIG`: the learned scorer's ablations from data the product generates.
//
// 1. Datasets: the training dataset (ablate.train_config, train_episodes_per_mode, seed) and one
//    test dataset per ablate.test_configs entry, all with ablate.test_seed, so every engine plays
//    the same scenes. A dataset already complete in OUT/data is reused, an interrupted one resumed.
// 2. Runs: the trainer (the config's trainer: block) on every training episode with each history
//    length of ablate.history, and with the default history on the success episodes only and on
//    as few episodes of every mode (the size-matched control).
//    A model already in OUT/models is reused, a run with checkpoints but no model resumed.
// 3. Evaluations: every run on the in-source test set, the default run and the baselines on every
//    test set; OUT/ablation.md and .json get the tables (core/workflows/ablation.h).
#include <cmath>
#include <filesystem>
#include <iostream>

#include "core/cli/commands.h"
#include "core/common/files.h"
#include "core/config/pipeline_config.h"
#include "core/dataset/hdf5_reader.h"
#include "core/workflows/ablation.h"
#include "core/plugin_loader/plugin_registry.h"

namespace fs = std::filesystem;

namespace densereward::cli {
namespace {

std::string resolve(const std::string& path, const std::string& base) {
  if (fs::path(path).is_absolute() || base.empty()) return path;
  return (fs::path(base) / path).lexically_normal().string();
}

// The physics plugin a pipeline config names: the source its episodes carry.
std::string source_of(const std::string& config, PluginRegistry& registry) {
  return PipelineConfig::load(config, {}, registry).require("physics").plugin;
}

// Makes (or finishes) a dataset unless it is complete already.
void ensure_dataset(const GlobalOptions& g, const std::string& config, const std::string& dir, int per_mode,
                    std::uint64_t seed, int workers) {
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "stats.json", ec) && !shard_files(dir).empty()) {
    std::cerr << "ablate: using the dataset in " << dir << "\n";
    return;
  }
  GenerateOptions o;
  o.episodes_per_mode = per_mode;
  o.seed = seed;
  o.out_dir = dir;
  o.previews = false;
  o.workers = workers;
  const bool resume = fs::exists(fs::path(dir) / "run.json", ec);
  std::cerr << "ablate: " << (resume ? "resuming" : "generating") << " " << dir << " from " << config << " (" << per_mode
            << " episodes per mode, seed " << seed << ")\n";
  const int code = generate(g, config, o, "", resume ? dir : "");
  if (code != 0) throw RunError("ablate: generating " + dir + " failed (exit code " + std::to_string(code) + ")");
}

EvalReport evaluate_into(const std::string& dataset, Scorer& scorer, const std::string& name, const std::string& camera,
                         const fs::path& out) {
  DatasetReader data(dataset);
  EvalOptions eo;
  eo.camera = camera;
  EvalReport report = evaluate(data, scorer, name, eo);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw RunError("cannot create '" + out.string() + "': " + ec.message());
  write_file_atomic((out / "eval.md").string(), eval_markdown(report));
  write_file_atomic((out / "eval.json").string(), eval_json(report));
  write_file_atomic((out / "eval.csv").string(), eval_csv(report));
  return report;
}

}  // namespace

int ablate(const GlobalOptions& g, const std::string& file) {
  PluginRegistry registry(PluginRegistry::default_search_dirs(g.plugin_paths));
  std::vector<Override> overrides;
  for (const auto& s : g.overrides) overrides.push_back(parse_override(s));
  const PipelineConfig cfg = PipelineConfig::load(file, overrides, registry);
  const Params& p = cfg.require("ablate").extras;
  const std::string base = cfg.base_dir();
  const fs::path out = p.get_string("out");
  const std::string camera = p.get_string("camera");
  const int workers = static_cast<int>(p.get_int("workers"));
  const int default_history = static_cast<int>(p.get_int("default_history"));
  const std::vector<std::string> test_configs = p.get_strings("test_configs");
  const std::vector<double> test_counts = p.get_doubles("test_episodes_per_mode");
  if (test_configs.empty()) throw ConfigError(file + ": ablate.test_configs is empty; name at least the in-source config");
  if (test_counts.empty()) throw ConfigError(file + ": ablate.test_episodes_per_mode is empty");
  // The trainer: the config's block, or the learned trainer's defaults.
  const ConfigBlock* trainer_block = cfg.slot("trainer");
  auto make_run_trainer = [&](int history) {
    if (trainer_block == nullptr)
      return make_trainer(GlobalOptions{g.plugin_paths, {}}, registry, "learned_trainer",
                          {{"trainer.history", std::to_string(history)}});
    Params params = trainer_block->params;
    params.set("history", static_cast<std::int64_t>(history));
    return registry.create<RewardTrainer>(*trainer_block->factory, params);
  };
  const std::string trainer_name = trainer_block ? trainer_block->plugin : "learned_trainer";
  // Generation and scorers see none of this command's --set keys (they are the ablate config's).
  const GlobalOptions plain{g.plugin_paths, {}};

  Ablation a;
  a.test_seed = static_cast<std::uint64_t>(p.get_int("test_seed"));
  a.default_history = default_history;
  const std::string train_config = resolve(p.get_string("train_config"), base);
  a.train_source = source_of(train_config, registry);
  a.train_dataset = (out / "data" / ("train_" + a.train_source)).string();
  ensure_dataset(plain, train_config, a.train_dataset, static_cast<int>(p.get_int("train_episodes_per_mode")),
                 static_cast<std::uint64_t>(p.get_int("seed")), workers);
  for (size_t i = 0; i < test_configs.size(); ++i) {
    const std::string config = resolve(test_configs[i], base);
    const std::string source = source_of(config, registry);
    if (a.test_datasets.count(source))
      throw ConfigError(file + ": ablate.test_configs names two configs of source '" + source + "'");
    const std::string dir = (out / "data" / ("test_" + source)).string();
    ensure_dataset(plain, config, dir, static_cast<int>(test_counts[std::min(i, test_counts.size() - 1)]), a.test_seed,
                   workers);
    a.test_sources.push_back(source);
    a.test_datasets[source] = dir;
  }
  const std::string in_source = a.test_sources.front();

  struct Plan {
    std::string name;
    int history;
    bool failures;
    int per_mode = 0;
  };
  std::vector<Plan> plans;
  bool default_listed = false;
  for (double h : p.get_doubles("history")) {
    plans.push_back({"h" + std::to_string(static_cast<int>(h)), static_cast<int>(h), true});
    default_listed = default_listed || static_cast<int>(h) == default_history;
  }
  if (!default_listed) plans.push_back({"h" + std::to_string(default_history), default_history, true});
  plans.push_back({"h" + std::to_string(default_history) + "_success_only", default_history, false});
  // The size-matched control: every mode, but only as many episodes in all as the success-only
  // run has, so that "with failures" is not also "with more data".
  {
    std::map<std::string, int> per_mode;
    const DatasetReader train_data(a.train_dataset);
    for (const EpisodeSummary& e : train_data.episodes()) ++per_mode[e.failure_mode];
    const int success = per_mode.count("success") ? per_mode.at("success") : 0;
    const int k = std::max(1, static_cast<int>(std::lround(static_cast<double>(success) / std::max<size_t>(1, per_mode.size()))));
    plans.push_back({"h" + std::to_string(default_history) + "_size_matched", default_history, true, k});
  }

  for (const Plan& plan : plans) {
    AblationRun run;
    run.name = plan.name;
    run.history = plan.history;
    run.failures = plan.failures;
    run.per_mode = plan.per_mode;
    const fs::path model = out / "models" / (plan.name + ".pt");
    const std::string record = model.string() + ".json";
    std::error_code ec;
    fs::create_directories(model.parent_path(), ec);
    TrainOutcome t;
    if (fs::exists(model, ec) && fs::exists(record, ec)) {
      std::cerr << "ablate: using the model " << model.string() << "\n";
      t = read_training_record(record);
    } else {
      std::cerr << "ablate: training " << plan.name << " (history " << plan.history << ", "
                << (!plan.failures      ? "success episodes only"
                    : plan.per_mode > 0 ? "all modes, " + std::to_string(plan.per_mode) + " episodes each"
                                        : "all modes")
                << ")\n";
      auto trainer = make_run_trainer(plan.history);
      TrainingSelection sel;
      sel.camera = camera;
      sel.split = "all";  // the test sets are separate datasets
      if (!plan.failures) sel.modes = {"success"};
      sel.episodes_per_mode = plan.per_mode;
      const std::string checkpoints = model.string() + ".checkpoints";
      const bool resume = fs::exists(checkpoints, ec) && !fs::is_empty(checkpoints, ec);
      t = train_model(*trainer, a.train_dataset, sel, model.string(), checkpoints, resume, true);
      if (t.result.stopped) {
        std::cerr << "ablate: interrupted; run the same command again to continue\n";
        return 1;
      }
      write_training_record(record, a.train_dataset, trainer_name, *trainer, t);
    }
    run.data = t.data;
    run.training = t.result;
    run.peak_rss_mb = t.peak_rss_mb;
    GlobalOptions with_model{g.plugin_paths, {"scorer.model=" + fs::absolute(model).string()}};
    auto scorer = make_scorer(with_model, registry, p.get_string("scorer"));
    for (const std::string& source : a.test_sources) {
      if (source != in_source && !(plan.failures && plan.per_mode == 0 && plan.history == default_history)) continue;
      run.tests[source] = evaluate_into(a.test_datasets[source], *scorer, p.get_string("scorer"),
                                        camera, out / "eval" / (plan.name + "_on_" + source));
      std::cerr << "ablate: " << plan.name << " on " << source << ": MAE " << ablation_mae(run, source) << "\n";
    }
    a.runs.push_back(std::move(run));
  }
  for (const std::string& name : p.get_strings("baselines")) {
    auto scorer = make_scorer(plain, registry, name);
    for (const std::string& source : a.test_sources)
      a.baselines[name][source] =
          evaluate_into(a.test_datasets[source], *scorer, name, camera, out / "eval" / (name + "_on_" + source));
  }
  const std::string md = ablation_markdown(a);
  write_file_atomic((out / "ablation.md").string(), md);
  write_file_atomic((out / "ablation.json").string(), ablation_json(a));
  std::cout << md << "\nwrote " << (out / "ablation.md").string() << ", ablation.json, models/ and eval/\n";
  return 0;
}

}  // namespace densereward::cli
