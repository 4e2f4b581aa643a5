// `densereward eval`, `shape`, `export swift` and `export lerobot`.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "core/cli/commands.h"
#include "core/common/errors.h"
#include "core/workflows/evaluate.h"
#include "core/workflows/export.h"
#include "core/workflows/shape.h"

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
  if (!ev.reports.empty() && !ev.reports[0].skipped.empty()) std::cerr << damaged_summary(ev.reports[0].skipped) << "\n";
  // A scorer that scored no frame measured nothing: its files say n/a, and the run fails.
  int status = 0;
  for (const EvalReport& rep : ev.reports) {
    if (!rep.scored_nothing()) continue;
    std::cerr << "error: " << rep.scored_nothing_text() << "\n";
    status = 1;
  }
  return status;
}

int shape(Context& ctx, const std::string& dataset, const std::string& scorer, const ShapeOptions& given) {
  ShapeOptions o = given;
  std::vector<DamagedEpisode> skipped;
  o.skipped = &skipped;
  const long rows = shape_rewards(ctx, dataset, scorer, o);
  std::cout << "wrote " << rows << " shaped rewards (" << o.rule << ", scorer " << scorer << ") to " << o.out << "\n";
  if (!skipped.empty()) std::cerr << damaged_summary(skipped) << "\n";
  return 0;
}

int export_swift_command(Context&, const std::string& dataset, const SwiftOptions& o, const std::string& out) {
  const SwiftExport r = export_swift_dataset(dataset, o, out);
  if (!r.skipped.empty()) std::cerr << damaged_summary(r.skipped) << "\n";
  std::cout << "wrote " << r.samples << " samples of " << r.episodes << " episodes (split " << o.split.side << ") to "
            << out << " (history " << o.history << ", stride " << o.stride << " s, every " << o.every
            << " frames); the reward-model contract to " << r.contract_path
            << " (give it to the openai_vlm scorer as scorer.contract)\n";
  return 0;
}

int export_lerobot_command(Context&, const std::string& dataset, const LerobotOptions& o, const std::string& out) {
  const std::vector<DamagedEpisode> skipped = export_lerobot_dataset(dataset, o, out);
  if (!skipped.empty()) std::cerr << damaged_summary(skipped) << "\n";
  return 0;
}

}  // namespace densereward::cli
