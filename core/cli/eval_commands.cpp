// `densereward eval` and `densereward export swift`.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "core/cli/commands.h"
#include "core/config/pipeline_config.h"
#include "core/dataset/hdf5_reader.h"
#include "core/dataset/swift_export.h"
#include "core/evaluation/evaluator.h"
#include "core/plugin_loader/plugin_registry.h"

namespace fs = std::filesystem;

namespace densereward::cli {
namespace {

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  if (!out) throw RunError("cannot write '" + p.string() + "'");
}

}  // namespace

int eval(const GlobalOptions& g, const std::string& dataset, const std::string& scorer_name,
         const EvalCommandOptions& o) {
  PluginRegistry registry(PluginRegistry::default_search_dirs(g.plugin_paths));
  // The scorer block is checked like any config block: `--set scorer.value=0.3` reaches it.
  std::vector<Override> overrides{{"scorer.plugin", scorer_name}};
  for (const auto& s : g.overrides) overrides.push_back(parse_override(s));
  PipelineConfig cfg = PipelineConfig::parse("schema_version: 1\n", "--scorer " + scorer_name, fs::current_path().string(),
                                             overrides, registry);
  const ConfigBlock& b = cfg.require("scorer");
  auto scorer = registry.create<Scorer>(*b.factory, b.params);
  DatasetReader data(dataset);
  EvalOptions eo;
  eo.camera = o.camera;
  eo.split = o.split;
  eo.split_seed = o.split_seed;
  const EvalReport report = evaluate(data, *scorer, scorer_name, eo);
  const fs::path out = o.out_dir.empty() ? fs::path(dataset) / ("eval_" + scorer_name) : fs::path(o.out_dir);
  std::error_code ec;
  fs::create_directories(out / "plots", ec);
  if (ec) throw RunError("cannot create '" + out.string() + "': " + ec.message());
  write_file(out / "eval.md", eval_markdown(report));
  write_file(out / "eval.csv", eval_csv(report));
  write_file(out / "eval.json", eval_json(report));
  std::map<std::string, int> plotted;
  for (const EpisodeScore& e : report.episodes)
    if (plotted[e.mode]++ < o.plots_per_mode)
      write_eval_plot((out / "plots" / ("demo_" + std::to_string(e.index) + ".png")).string(), e, scorer_name);
  std::cout << eval_markdown(report) << "\nwrote eval.md, eval.csv, eval.json and plots/ to " << out.string() << "\n";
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
