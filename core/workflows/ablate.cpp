#include "core/workflows/ablate.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/dataset/hdf5_reader.h"
#include "core/dataset/scene_overlap.h"
#include "core/training/ablation_options.h"
#include "core/workflows/evaluate.h"
#include "core/workflows/generate.h"
#include "core/workflows/train.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

std::string resolve(const std::string& path, const std::string& base) {
  if (fs::path(path).is_absolute() || base.empty()) return path;
  return (fs::path(base) / path).lexically_normal().string();
}

// One training run of the ablation.
struct Plan {
  std::string name;
  int history;
  bool failures;
  int per_mode = 0;
  std::uint64_t seed = 0;  // the trainer's
};

// Step 1: the training and test datasets, named by their source.
void make_datasets(Context& plain, const PipelineConfig& cfg, const fs::path& out, Ablation& a,
                   const std::function<void(const Progress&)>& progress) {
  const AblateOptions o = ablate_options(cfg.require("ablate").extras);
  const std::string base = cfg.base_dir();
  const int workers = o.workers;
  const std::vector<std::string>& test_configs = o.test_configs;
  const std::vector<double>& test_counts = o.test_episodes_per_mode;
  auto source_of = [&](const std::string& config) { return plain.load(config).require("physics").plugin; };
  auto ensure = [&](const std::string& config, const std::string& dir, int per_mode, std::uint64_t seed) {
    if (!ensure_dataset(plain, config, dir, per_mode, seed, workers, progress))
      std::cerr << "ablate: using the dataset in " << dir << "\n";
  };
  const std::string train_config = resolve(o.train_config, base);
  a.train_source = source_of(train_config);
  a.train_dataset = (out / "data" / ("train_" + a.train_source)).string();
  ensure(train_config, a.train_dataset, o.train_episodes_per_mode, o.seed);
  for (size_t i = 0; i < test_configs.size(); ++i) {
    const std::string config = resolve(test_configs[i], base);
    const std::string source = source_of(config);
    if (a.test_datasets.count(source))
      throw ConfigError(cfg.source() + ": ablate.test_configs names two configs of source '" + source + "'");
    const std::string dir = (out / "data" / ("test_" + source)).string();
    ensure(config, dir, static_cast<int>(test_counts[std::min(i, test_counts.size() - 1)]), a.test_seed);
    a.test_sources.push_back(source);
    a.test_datasets[source] = dir;
  }
  // Imported test sets (a labelled robosuite dataset): named by their episodes' one source.
  for (const std::string& imported : o.imported_tests) {
    const std::string dir = resolve(imported, base);
    const DatasetReader data(dir);
    std::string source;
    for (const EpisodeSummary& e : data.episodes()) {
      if (!source.empty() && e.source != source)
        throw ConfigError(cfg.source() + ": ablate.imported_tests: '" + dir + "' mixes the sources '" + source +
                          "' and '" + e.source + "'; give one dataset per source");
      source = e.source;
    }
    if (source.empty()) throw ConfigError(cfg.source() + ": ablate.imported_tests: '" + dir + "' has no episodes");
    if (a.test_datasets.count(source))
      throw ConfigError(cfg.source() + ": ablate.imported_tests: '" + dir + "' is of source '" + source +
                        "', which another test set already is");
    a.test_sources.push_back(source);
    a.test_datasets[source] = dir;
  }
  // Before minutes of training: no test set may replay a training scene (ablate.seed and
  // ablate.test_seed equal, or a dataset directory filled by hand).
  const SceneSet trained = scene_set(DatasetReader(a.train_dataset), "training set");
  for (const std::string& source : a.test_sources)
    refuse_shared_scenes(trained, scene_set(DatasetReader(a.test_datasets[source]), "test set"));
}

// Step 2's list: every history length, the default one on success episodes only, and the
// size-matched control (every mode, but only as many episodes in all as the success-only run has,
// so that "with failures" is not also "with more data").
std::vector<Plan> make_plans(const AblateOptions& o, const Ablation& a) {
  std::vector<Plan> plans;
  const int h = a.default_history;
  bool default_listed = false;
  for (double x : o.history) {
    plans.push_back({"h" + std::to_string(static_cast<int>(x)), static_cast<int>(x), true});
    default_listed = default_listed || static_cast<int>(x) == h;
  }
  if (!default_listed) plans.push_back({"h" + std::to_string(h), h, true});
  plans.push_back({"h" + std::to_string(h) + "_success_only", h, false});
  std::map<std::string, int> per_mode;
  const DatasetReader train_data(a.train_dataset);
  for (const EpisodeSummary& e : train_data.episodes()) ++per_mode[e.failure_mode];
  const int success = per_mode.count("success") ? per_mode.at("success") : 0;
  const int k =
      std::max(1, static_cast<int>(std::lround(static_cast<double>(success) / std::max<size_t>(1, per_mode.size()))));
  plans.push_back({"h" + std::to_string(h) + "_size_matched", h, true, k});
  // Every plan once per trainer seed.
  std::vector<Plan> seeded;
  for (double s : o.trainer_seeds)
    for (Plan plan : plans) {
      plan.seed = static_cast<std::uint64_t>(s);
      plan.name += "_seed" + std::to_string(plan.seed);
      seeded.push_back(plan);
    }
  return seeded;
}

// Step 2 for one plan: the model (trained, resumed or reused) and its record.
TrainOutcome train_plan(Context& ctx, const PipelineConfig& cfg, const Plan& plan, const Ablation& a,
                        const fs::path& model) {
  const std::string record = model.string() + ".json";
  std::error_code ec;
  fs::create_directories(model.parent_path(), ec);
  if (fs::exists(model, ec) && fs::exists(record, ec)) {
    std::cerr << "ablate: using the model " << model.string() << "\n";
    return read_training_record(record);
  }
  std::cerr << "ablate: training " << plan.name << " (history " << plan.history << ", "
            << (!plan.failures      ? "success episodes only"
                : plan.per_mode > 0 ? "all modes, " + std::to_string(plan.per_mode) + " episodes each"
                                    : "all modes")
            << ")\n";
  // The trainer: the config's block, or the learned trainer's defaults.
  const ConfigBlock* block = cfg.slot("trainer");
  PluginPtr<RewardTrainer> trainer;
  Params params;
  if (block == nullptr) {
    trainer = ctx.with_overrides({}).make_trainer("learned_trainer", {{"trainer.history", std::to_string(plan.history)},
                                                                       {"trainer.seed", std::to_string(plan.seed)}},
                                                  &params);
  } else {
    params = block->params;
    params.set("history", static_cast<std::int64_t>(plan.history));
    if (params.has("seed")) params.set("seed", static_cast<std::int64_t>(plan.seed));
    trainer = ctx.registry().create<RewardTrainer>(*block->factory, params);
  }
  TrainingSelection sel;
  sel.camera = ablate_options(cfg.require("ablate").extras).camera;
  sel.split = "all";  // the test sets are separate datasets
  if (!plan.failures) sel.modes = {"success"};
  sel.episodes_per_mode = plan.per_mode;
  const std::string checkpoints = model.string() + ".checkpoints";
  const bool resume = fs::exists(checkpoints, ec) && !fs::is_empty(checkpoints, ec);
  TrainOutcome t = train_model(ctx, *trainer, a.train_dataset, sel, model.string(), checkpoints, resume, true);
  if (t.result.stopped) throw RunError("ablate: interrupted; run the same command again to continue");
  inherit_start_model(params, t);
  write_training_record(record, a.train_dataset, block ? block->plugin : "learned_trainer", *trainer, t);
  return t;
}

}  // namespace

Ablation ablate(Context& ctx, const std::string& file, const std::function<void(const Progress&)>& progress) {
  const PipelineConfig cfg = ctx.load(file);
  const AblateOptions o = ablate_options(cfg.require("ablate").extras);
  const fs::path out = o.out;
  const std::string camera = o.camera;
  // Generation and scorers see none of this command's --set keys (they are the ablate config's).
  Context plain = ctx.with_overrides({});

  Ablation a;
  std::vector<std::string> unscored;  // evaluations that scored no frame
  a.out_dir = out.string();
  a.test_seed = o.test_seed;
  a.default_history = o.default_history;
  make_datasets(plain, cfg, out, a, progress);
  const std::string in_source = a.test_sources.front();
  EvalOptions eo;
  eo.camera = camera;
  for (const Plan& plan : make_plans(o, a)) {
    const fs::path model = out / "models" / (plan.name + ".pt");
    const TrainOutcome t = train_plan(ctx, cfg, plan, a, model);
    AblationRun run;
    run.name = plan.name;
    run.history = plan.history;
    run.failures = plan.failures;
    run.per_mode = plan.per_mode;
    run.seed = plan.seed;
    run.data = t.data;
    run.training = t.result;
    run.peak_rss_mb = t.peak_rss_mb;
    Context with_model = ctx.with_overrides({"scorer.model=" + fs::absolute(model).string()});
    auto scorer = with_model.make_scorer(o.scorer);
    for (const std::string& source : a.test_sources) {
      if (source != in_source && !(plan.failures && plan.per_mode == 0 && plan.history == a.default_history)) continue;
      const DatasetReader data(a.test_datasets[source]);
      run.tests[source] = evaluate_into(data, *scorer, o.scorer, eo,
                                        (out / "eval" / (plan.name + "_on_" + source)).string(), 0);
      if (run.tests[source].scored_nothing())
        unscored.push_back("row " + plan.name + " on " + source + ": " + run.tests[source].scored_nothing_text());
      std::cerr << "ablate: " << plan.name << " on " << source << ": MAE " << ablation_mae(run, source) << "\n";
    }
    a.runs.push_back(std::move(run));
  }
  for (const std::string& name : o.baselines) {
    auto scorer = plain.make_scorer(name);
    for (const std::string& source : a.test_sources) {
      const DatasetReader data(a.test_datasets[source]);
      a.baselines[name][source] =
          evaluate_into(data, *scorer, name, eo, (out / "eval" / (name + "_on_" + source)).string(), 0);
      if (a.baselines[name][source].scored_nothing())
        unscored.push_back("baseline on " + source + ": " + a.baselines[name][source].scored_nothing_text());
    }
  }
  write_file_atomic((out / "ablation.md").string(), ablation_markdown(a));
  write_file_atomic((out / "ablation.json").string(), ablation_json(a));
  // A row whose scorer scored nothing measured nothing: the tables say n/a there, the run fails.
  if (!unscored.empty()) {
    std::string text = "ablate: " + std::to_string(unscored.size()) + " evaluation(s) scored no frame (ablation.md gives n/a):";
    for (const std::string& u : unscored) text += "\n  " + u;
    throw RunError(text);
  }
  return a;
}

}  // namespace densereward
