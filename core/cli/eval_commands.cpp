// `densereward eval` and `densereward export swift`.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "core/cli/commands.h"
#include "core/common/files.h"
#include "core/config/pipeline_config.h"
#include "core/dataset/hdf5_reader.h"
#include "core/dataset/swift_export.h"
#include "core/evaluation/evaluator.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/rl/reward_shaping.h"

namespace fs = std::filesystem;

namespace densereward::cli {
// The scorer named on the command line, its block checked like any config block (so
// `--set scorer.value=0.3` reaches it). With several scorers in one command, each gets the
// `scorer.KEY` keys it declares; a key none of them declares is an error.
PluginPtr<Scorer> make_scorer(const GlobalOptions& g, PluginRegistry& registry, const std::string& name,
                              const std::vector<std::string>& together) {
  std::vector<Override> overrides{{"scorer.plugin", name}};
  auto declares = [&](const std::string& scorer, const std::string& key) {
    for (const ParamSpec& s : registry.resolve("scorer", scorer).params)
      if (s.name == key) return true;
    return false;
  };
  for (const auto& text : g.overrides) {
    Override o = parse_override(text);
    const std::string prefix = "scorer.";
    if (together.size() > 1 && o.path.rfind(prefix, 0) == 0) {
      const std::string key = o.path.substr(prefix.size(), o.path.find('.', prefix.size()) - prefix.size());
      bool anyone = false;
      for (const std::string& other : together) anyone = anyone || (other != "ideal" && declares(other, key));
      if (!anyone) {
        std::string names;
        for (const std::string& other : together) names += (names.empty() ? "" : ", ") + other;
        throw ConfigError("--set " + text + ": no scorer of this command (" + names + ") has the key '" + key + "'");
      }
      if (!declares(name, key)) continue;
    }
    overrides.push_back(std::move(o));
  }
  PipelineConfig cfg =
      PipelineConfig::parse("schema_version: 1\n", "--scorer " + name, fs::current_path().string(), overrides, registry);
  const ConfigBlock& b = cfg.require("scorer");
  return registry.create<Scorer>(*b.factory, b.params);
}

int eval(const GlobalOptions& g, const std::string& dataset, const std::vector<std::string>& scorer_names,
         const EvalCommandOptions& o) {
  if (scorer_names.empty()) throw ConfigError("eval needs --scorer NAME (repeatable)");
  PluginRegistry registry(PluginRegistry::default_search_dirs(g.plugin_paths));
  std::vector<PluginPtr<Scorer>> scorers;  // all made first: a bad key fails before any scoring
  for (const std::string& name : scorer_names) scorers.push_back(make_scorer(g, registry, name, scorer_names));
  DatasetReader data(dataset);
  EvalOptions eo;
  eo.camera = o.camera;
  eo.split = o.split;
  eo.split_seed = o.split_seed;
  const bool several = scorer_names.size() > 1;
  std::vector<EvalReport> reports;
  for (size_t i = 0; i < scorers.size(); ++i) {
    const std::string& scorer_name = scorer_names[i];
    const EvalReport report = evaluate(data, *scorers[i], scorer_name, eo);
    const fs::path out = o.out_dir.empty() ? fs::path(dataset) / ("eval_" + scorer_name)
                         : several          ? fs::path(o.out_dir) / scorer_name
                                            : fs::path(o.out_dir);
    std::error_code ec;
    fs::create_directories(out / "plots", ec);
    if (ec) throw RunError("cannot create '" + out.string() + "': " + ec.message());
    write_file_atomic((out / "eval.md").string(), eval_markdown(report));
    write_file_atomic((out / "eval.csv").string(), eval_csv(report));
    write_file_atomic((out / "eval.json").string(), eval_json(report));
    std::map<std::string, int> plotted;
    for (const EpisodeScore& e : report.episodes)
      if (plotted[e.mode]++ < o.plots_per_mode)
        write_eval_plot((out / "plots" / ("demo_" + std::to_string(e.index) + ".png")).string(), e, scorer_name);
    if (!several) std::cout << eval_markdown(report);
    std::cout << "\nwrote eval.md, eval.csv, eval.json and plots/ to " << out.string() << "\n";
    reports.push_back(report);
  }
  if (several) {
    std::vector<const EvalReport*> rows;
    for (const EvalReport& r : reports) rows.push_back(&r);
    const std::string table = "# Evaluation\n\nMAE per failure mode (lower is better), VOC on successful episodes "
                              "(higher is better).\n\n" + eval_table_markdown(rows);
    const fs::path out = o.out_dir.empty() ? fs::path(dataset) / "eval_table.md" : fs::path(o.out_dir) / "eval_table.md";
    write_file_atomic(out.string(), table);
    std::cout << "\n" << table << "\nwrote " << out.string() << "\n";
  }
  return 0;
}

int shape(const GlobalOptions& g, const std::string& dataset, const std::string& scorer_name,
          const ShapeCommandOptions& o) {
  if (o.rule != "ppo" && o.rule != "dsrl") throw ConfigError("--rule must be ppo or dsrl, not '" + o.rule + "'");
  PluginRegistry registry(PluginRegistry::default_search_dirs(g.plugin_paths));
  auto scorer = make_scorer(g, registry, scorer_name);
  DatasetReader data(dataset);
  EvalOptions eo;
  eo.camera = o.camera;
  const EvalReport report = evaluate(data, *scorer, scorer_name, eo);
  std::ofstream out(o.out);
  if (!out) throw RunError("cannot write '" + o.out + "'");
  out << "episode,failure_mode,step,r_sim,r_model,r_shaped\n";
  PpoShaping ppo;
  ppo.chunk = o.chunk;
  ppo.max_steps = o.max_steps;
  long rows = 0;
  for (const EpisodeScore& e : report.episodes) {
    const size_t T = e.predicted.size();
    // The simulator's sparse reward: 1 on the last step of a completed task.
    std::vector<double> r_sim(T, 0.0), r_model(T);
    const bool success = e.mode == "success";
    if (success && T) r_sim.back() = 1.0;
    for (size_t t = 0; t < T; ++t) r_model[t] = std::isnan(e.predicted[t]) ? 0.0 : e.predicted[t];
    std::vector<double> shaped;
    if (o.rule == "ppo") {
      std::vector<double> at_ends;
      for (int t : chunk_ends(static_cast<int>(T), ppo.chunk)) at_ends.push_back(r_model[static_cast<size_t>(t)]);
      shaped = shape_ppo(r_sim, at_ends, ppo);
    } else {
      shaped = shape_dsrl(r_model, success);
    }
    for (size_t t = 0; t < T; ++t, ++rows)
      out << e.index << "," << e.mode << "," << t << "," << r_sim[t] << "," << r_model[t] << "," << shaped[t] << "\n";
  }
  if (!out) throw RunError("cannot write '" + o.out + "' (is the disk full?)");
  std::cout << "wrote " << rows << " shaped rewards (" << o.rule << ", scorer " << scorer_name << ") to " << o.out << "\n";
  return 0;
}

int export_swift_command(const GlobalOptions&, const std::string& dataset, const SwiftOptions& o,
                         const std::string& out) {
  DatasetReader data(dataset);
  const long n = export_swift(data, o, out);
  std::cout << "wrote " << n << " samples to " << out << " (history " << o.history << ", stride " << o.stride
            << ", every " << o.every << " frames)\n";
  return 0;
}

}  // namespace densereward::cli
