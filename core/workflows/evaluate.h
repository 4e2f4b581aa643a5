// The evaluate workflow: scorers on a dataset, each report written to a directory of its own
// (eval.md, eval.csv, eval.json, plots/), and with several scorers one table of them all.
#pragma once

#include <string>
#include <vector>

#include "core/evaluation/evaluator.h"
#include "core/workflows/context.h"

namespace densereward {

struct EvaluateRequest {
  std::string dataset;
  std::vector<std::string> scorers;  // plugin names; their keys come from the context's scorer.KEY overrides
  EvalOptions options;
  std::string out_dir;               // default DATASET/eval_SCORER; with several scorers OUT/SCORER each
  int plots_per_mode = 3;
  bool skip_damaged = false;         // leave damaged episodes out (listed) instead of refusing the dataset
};

struct Evaluation {
  std::vector<EvalReport> reports;       // one per scorer, in the request's order
  std::vector<std::string> directories;  // where each report was written
  std::string table_file;                // eval_table.md with several scorers, else ""
  std::string table;                     // its text
};

// Every scorer is made before any is run, so a bad key fails before minutes of scoring.
Evaluation evaluate_scorers(Context& ctx, const EvaluateRequest& request);

// One scorer's report on a dataset written into `out` (eval.md, eval.json, eval.csv; plots of the
// first `plots_per_mode` episodes of every mode when > 0).
EvalReport evaluate_into(const DatasetReader& data, Scorer& scorer, const std::string& name, const EvalOptions& options,
                         const std::string& out, int plots_per_mode);

}  // namespace densereward
