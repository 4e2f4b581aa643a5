// `densereward eval`, `shape` and `export swift`.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "core/cli/commands.h"
#include "core/common/errors.h"
#include "core/dataset/hdf5_reader.h"
#include "core/rl/reward_shaping.h"
#include "core/workflows/evaluate.h"
#include "core/workflows/export.h"

namespace fs = std::filesystem;

namespace densereward::cli {

int eval(Context& ctx, const EvaluateRequest& r) {
  const Evaluation ev = evaluate_scorers(ctx, r);
  const bool several = ev.reports.size() > 1;
  for (size_t i = 0; i < ev.reports.size(); ++i) {
    if (!several) std::cout << eval_markdown(ev.reports[i]);
    std::cout << "\nwrote eval.md, eval.csv, eval.json and plots/ to " << ev.directories[i] << "\n";
  }
  if (several) std::cout << "\n" << ev.table << "\nwrote " << ev.table_file << "\n";
  // A scorer that scored no frame measured nothing: its files say n/a, and the run fails.
  int status = 0;
  for (const EvalReport& rep : ev.reports) {
    if (!rep.scored_nothing()) continue;
    std::cerr << "error: " << rep.scored_nothing_text() << "\n";
    status = 1;
  }
  return status;
}

int shape(Context& ctx, const std::string& dataset, const std::string& scorer_name, const ShapeCommandOptions& o) {
  if (o.rule != "ppo" && o.rule != "dsrl") throw ConfigError("--rule must be ppo or dsrl, not '" + o.rule + "'");
  auto scorer = ctx.make_scorer(scorer_name);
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

int export_swift_command(Context&, const std::string& dataset, const SwiftOptions& o, const std::string& out) {
  const SwiftExport r = export_swift_dataset(dataset, o, out);
  std::cout << "wrote " << r.samples << " samples of " << r.episodes << " episodes (split " << o.split.side << ") to "
            << out << " (history " << o.history << ", stride " << o.stride << " s, every " << o.every
            << " frames); the reward-model contract to " << r.contract_path
            << " (give it to the openai_vlm scorer as scorer.contract)\n";
  return 0;
}

int export_lerobot_command(Context&, const std::string& dataset, const LerobotOptions& o, const std::string& out) {
  export_lerobot_dataset(dataset, o, out);
  return 0;
}

}  // namespace densereward::cli
