#include "core/workflows/shape.h"

#include <cmath>
#include <sstream>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/dataset/hdf5_reader.h"
#include "core/evaluation/evaluator.h"
#include "core/rl/reward_shaping.h"

namespace densereward {

long shape_rewards(Context& ctx, const std::string& dataset, const std::string& scorer_name, const ShapeOptions& o) {
  if (o.rule != "ppo" && o.rule != "dsrl") throw ConfigError("--rule must be ppo or dsrl, not '" + o.rule + "'");
  auto scorer = ctx.make_scorer(scorer_name);
  DatasetReader data(dataset, o.skip_damaged);
  EvalOptions eo;
  eo.camera = o.camera;
  const EvalReport report = evaluate(data, *scorer, scorer_name, eo);
  if (o.skipped != nullptr) *o.skipped = report.skipped;
  std::ostringstream out;
  out << "episode,failure_mode,step,r_sim,r_model,r_shaped\n";
  PpoShaping ppo;
  ppo.chunk = o.chunk;
  ppo.max_steps = o.max_steps;
  long rows = 0;
  for (const EpisodeScore& e : report.episodes) {
    const size_t T = e.predicted.size();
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
  write_file_atomic(o.out, out.str());
  return rows;
}

}  // namespace densereward
