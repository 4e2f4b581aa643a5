#include "core/workflows/evaluate.h"

#include <filesystem>
#include <map>

#include "core/common/errors.h"
#include "core/common/files.h"

namespace fs = std::filesystem;

namespace densereward {

EvalReport evaluate_into(const DatasetReader& data, Scorer& scorer, const std::string& name, const EvalOptions& options,
                         const std::string& out_dir, int plots_per_mode) {
  EvalReport report = evaluate(data, scorer, name, options);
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
  DatasetReader data(r.dataset);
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
