#include "core/workflows/evaluate.h"

#include <filesystem>
#include <map>
#include <mutex>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/dataset/episode_split.h"
#include "core/evaluation/knn_reference.h"
#include "core/workflows/train.h"

namespace fs = std::filesystem;

namespace densereward {

EvalReport evaluate_into(const DatasetReader& data, Scorer& scorer, const std::string& name, const EvalOptions& options,
                         const std::string& out_dir, int plots_per_mode) {
  EvalReport report = evaluate(data, scorer, name, options);
  // The kNN reference for this scorer's history, once per dataset, split and history.
  static std::mutex cache_mutex;
  static std::map<std::string, std::map<std::string, double>> cache;
  const std::string key = data.dir() + "|" + options.split + "|" + std::to_string(options.split_seed) + "|" +
                          std::to_string(scorer.history_length()) + "|" + std::to_string(scorer.history_stride());
  {
    std::lock_guard<std::mutex> lock(cache_mutex);
    if (auto it = cache.find(key); it != cache.end()) report.knn_reference = it->second;
  }
  if (report.knn_reference.empty()) {
    KnnReferenceOptions fo;
    fo.history = std::max(0, scorer.history_length());
    fo.stride = scorer.history_stride();
    report.knn_reference = knn_reference(data, split_indices(data, options.split_options()), fo).mae;
    std::lock_guard<std::mutex> lock(cache_mutex);
    cache[key] = report.knn_reference;
  }
  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(plots_per_mode > 0 ? out / "plots" : out, ec);
  if (ec) throw RunError("cannot create '" + out.string() + "': " + ec.message());
  write_file_atomic((out / "eval.md").string(), eval_markdown(report));
  write_file_atomic((out / "eval.csv").string(), eval_csv(report));
  write_file_atomic((out / "eval.json").string(), eval_json(report));
  std::map<std::string, int> plotted;
  for (const EpisodeScore& e : report.episodes)
    if (plotted[e.mode]++ < plots_per_mode)
      write_eval_plot((out / "plots" / ("demo_" + std::to_string(e.index) + ".png")).string(), e, name);
  return report;
}

Evaluation evaluate_scorers(Context& ctx, const EvaluateRequest& r) {
  if (r.scorers.empty()) throw ConfigError("eval needs --scorer NAME (repeatable)");
  std::vector<PluginPtr<Scorer>> scorers;
  for (const std::string& name : r.scorers) scorers.push_back(ctx.make_scorer(name, r.scorers));
  DatasetReader data(r.dataset, r.skip_damaged);
  // A model tested on scenes it was trained on reports an optimistic error: refused before scoring.
  const std::vector<int> evaluated = split_indices(data, r.options.split_options());
  refuse_models_trained_on(ctx, scene_set(data, "test set", &evaluated));
  const bool several = r.scorers.size() > 1;
  Evaluation out;
  for (size_t i = 0; i < scorers.size(); ++i) {
    const std::string& name = r.scorers[i];
    const fs::path dir = r.out_dir.empty() ? fs::path(r.dataset) / ("eval_" + name)
                         : several          ? fs::path(r.out_dir) / name
                                            : fs::path(r.out_dir);
    out.reports.push_back(evaluate_into(data, *scorers[i], name, r.options, dir.string(), r.plots_per_mode));
    out.directories.push_back(dir.string());
  }
  if (several) {
    std::vector<const EvalReport*> rows;
    for (const EvalReport& rep : out.reports) rows.push_back(&rep);
    out.table = "# Evaluation\n\nMAE per failure mode (lower is better), VOC on successful episodes "
                "(higher is better).\n\n" + eval_table_markdown(rows);
    out.table_file = ((r.out_dir.empty() ? fs::path(r.dataset) : fs::path(r.out_dir)) / "eval_table.md").string();
    write_file_atomic(out.table_file, out.table);
  }
  return out;
}

}  // namespace densereward
