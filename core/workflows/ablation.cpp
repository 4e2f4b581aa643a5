#include "core/workflows/ablation.h"

#include <cmath>
#include <functional>
#include <iomanip>
#include <set>
#include <sstream>

#include "core/common/json.h"

namespace densereward {
namespace {

// The paper's figures (its Tables 4 and 5), printed beside the product's.
constexpr double kPaperWithFailures = 0.0809, kPaperWithoutFailures = 0.1312;
constexpr double kPaperHistory[] = {0.096, 0.088, 0.081, 0.086};

// The runs of one row (one per trainer seed), in order.
std::vector<const AblationRun*> find_runs(const Ablation& a, int history, bool failures, bool size_matched = false) {
  std::vector<const AblationRun*> out;
  for (const AblationRun& r : a.runs)
    if (r.history == history && r.failures == failures && (r.per_mode > 0) == size_matched) out.push_back(&r);
  return out;
}

std::string number(double v, int digits = 4) {
  if (std::isnan(v)) return "n/a";  // measured over no frames
  if (v < 0) return "–";
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

// The mean of the values a row's runs give (negative: absent; NaN: measured over no frames), with
// their sample standard deviation when there are several: "0.1200 ± 0.0040".
std::string mean_sd(const std::vector<const AblationRun*>& runs, const std::function<double(const AblationRun&)>& value,
                    int digits = 4) {
  std::vector<double> v;
  bool unmeasured = false;
  for (const AblationRun* r : runs) {
    const double x = value(*r);
    unmeasured = unmeasured || std::isnan(x);
    if (x >= 0) v.push_back(x);
  }
  if (v.empty()) return unmeasured ? "n/a" : "–";
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  if (v.size() == 1) return number(m, digits);
  double q = 0;
  for (double x : v) q += (x - m) * (x - m);
  return number(m, digits) + " ± " + number(std::sqrt(q / static_cast<double>(v.size() - 1)), digits);
}

std::set<std::string> modes_of(const Ablation& a) {
  std::set<std::string> modes;
  for (const AblationRun& r : a.runs)
    for (const auto& [src, report] : r.tests)
      for (const auto& [s, m] : report.mae)
        for (const auto& [mode, v] : m)
          if (mode != "all") modes.insert(mode);
  return modes;
}

}  // namespace

double ablation_mae(const AblationRun& run, const std::string& source, const std::string& mode) {
  auto t = run.tests.find(source);
  if (t == run.tests.end()) return -1;
  auto all = t->second.mae.find("all");
  if (all == t->second.mae.end()) return -1;
  auto m = all->second.find(mode);
  return m == all->second.end() ? -1 : m->second;
}

std::string ablation_markdown(const Ablation& a) {
  std::ostringstream os;
  const std::string in = a.test_sources.empty() ? a.train_source : a.test_sources.front();
  os << "# Ablations of the learned reward model\n\n"
     << "Trained on `" << a.train_dataset << "` (source " << a.train_source << "); tested on datasets generated with seed "
     << a.test_seed << " on each engine (the same scenes and modes on each): ";
  for (size_t i = 0; i < a.test_sources.size(); ++i)
    os << (i ? ", " : "") << a.test_sources[i] << " `" << a.test_datasets.at(a.test_sources[i]) << "`";
  os << ". MAE over every frame of the test set (lower is better); the in-source test set (" << in
     << ") holds all the modes, failures included. A row trained with several trainer seeds gives the mean ± the "
        "sample standard deviation over them. Paper figures are for its 4B-parameter VLM on its own benchmark: "
        "the directions are comparable, the numbers are not.\n\n";

  const std::set<std::string> modes = modes_of(a);
  os << "## Failure data (the paper's Table 4)\n\n| w/ Failure Data | training episodes | MAE | paper MAE";
  for (const auto& m : modes) os << " | " << m;
  os << " |\n|---|---|---|---";
  for (size_t i = 0; i < modes.size(); ++i) os << "|---";
  os << "|\n";
  const std::vector<const AblationRun*> failure_rows[] = {find_runs(a, a.default_history, false),
                                                          find_runs(a, a.default_history, true, true),
                                                          find_runs(a, a.default_history, true)};
  for (const auto& runs : failure_rows) {
    if (runs.empty()) continue;
    const AblationRun* r = runs.front();
    const std::string label = !r->failures    ? "✗ (success only)"
                              : r->per_mode > 0 ? "✓, as few episodes (" + std::to_string(r->per_mode) + " per mode)"
                                                : "✓";
    os << "| " << label << " | " << r->data.train_episodes << " | "
       << mean_sd(runs, [&](const AblationRun& x) { return ablation_mae(x, in); }) << " | "
       << (r->per_mode > 0 ? "–" : number(r->failures ? kPaperWithFailures : kPaperWithoutFailures));
    for (const auto& m : modes) os << " | " << mean_sd(runs, [&](const AblationRun& x) { return ablation_mae(x, in, m); }, 3);
    os << " |\n";
  }

  os << "\n## History frames (the paper's Table 5)\n\n| # History Frames";
  std::vector<std::vector<const AblationRun*>> hist;
  for (int h = 0; h <= 3; ++h)
    if (auto runs = find_runs(a, h, true); !runs.empty()) hist.push_back(runs);
  for (const auto& runs : hist) os << " | " << runs.front()->history;
  os << " |\n|---";
  for (size_t i = 0; i < hist.size(); ++i) os << "|---";
  os << "|\n| MAE (this product)";
  for (const auto& runs : hist) os << " | " << mean_sd(runs, [&](const AblationRun& x) { return ablation_mae(x, in); });
  os << " |\n| MAE (paper)";
  for (const auto& runs : hist) os << " | " << number(kPaperHistory[runs.front()->history], 3);
  os << " |\n| VOC (this product)";
  for (const auto& runs : hist)
    os << " | " << mean_sd(runs, [&](const AblationRun& x) { return x.tests.count(in) ? x.tests.at(in).voc : -1; }, 3);
  os << " |\n| kNN reference";
  for (const auto& runs : hist) {
    const AblationRun* r = runs.front();
    const auto t = r->tests.find(in);
    os << " | " << number(t != r->tests.end() && t->second.knn_reference.count("all") ? t->second.knn_reference.at("all") : -1, 3);
  }
  os << " |\n";

  os << "\n## Cross-source (not in the paper: it has one simulator)\n\n| scorer, trained on | ";
  for (size_t i = 0; i < a.test_sources.size(); ++i)
    os << (i ? " | " : "") << a.test_sources[i] << (i == 0 ? " (in-source)" : "");
  os << " |\n|---";
  for (size_t i = 0; i < a.test_sources.size(); ++i) os << "|---";
  os << "|\n";
  if (const auto runs = find_runs(a, a.default_history, true); !runs.empty()) {
    os << "| learned (H=" << runs.front()->history << "), " << a.train_source;
    for (const auto& s : a.test_sources) os << " | " << mean_sd(runs, [&](const AblationRun& x) { return ablation_mae(x, s); });
    os << " |\n";
  }
  for (const auto& [name, by_source] : a.baselines) {
    os << "| " << name << " (no training)";
    for (const auto& s : a.test_sources) {
      auto it = by_source.find(s);
      os << " | " << number(it == by_source.end() ? -1 : it->second.mae.at("all").at("all"));
    }
    os << " |\n";
  }
  // The same scenes on each engine: every learned run's paired difference from the in-source set,
  // and how many episodes of each mode every test set has behind it.
  if (const auto runs = find_runs(a, a.default_history, true); !runs.empty() && a.test_sources.size() > 1) {
    os << "\nPaired over the scenes both test sets hold (the same seed and mode; MAE on the source minus MAE "
          "in-source over the pairs' frames, with a 95% bootstrap interval resampling the pairs), per trainer "
          "seed:\n\n";
    for (size_t i = 1; i < a.test_sources.size(); ++i) {
      const std::string& s = a.test_sources[i];
      os << "- " << s << " - " << in << ":";
      for (const AblationRun* r : runs) {
        if (!r->tests.count(s) || !r->tests.count(in)) continue;
        const PairedDifference d = paired_mae_difference(r->tests.at(in), r->tests.at(s));
        os << " seed " << r->seed << " " << (d.difference > 0 ? "+" : "") << metric_text(d.difference) << " "
           << interval_text(d.interval) << " (" << d.pairs << " pairs);";
      }
      os << "\n";
    }
    os << "\nEpisodes per mode in each test set:";
    for (const auto& s : a.test_sources) {
      const auto t = runs.front()->tests.find(s);
      if (t == runs.front()->tests.end()) continue;
      std::map<std::string, int> per_mode;
      for (const EpisodeScore& e : t->second.episodes) ++per_mode[e.mode];
      os << " " << s << " (";
      bool first = true;
      for (const auto& [mode, n] : per_mode) {
        os << (first ? "" : ", ") << mode << " " << n;
        first = false;
      }
      os << ");";
    }
    os << "\n";
  }

  os << "\n## The learned scorer beside the oracle and the baselines, per mode and source\n\n";
  std::vector<const EvalReport*> rows;
  std::vector<EvalReport> renamed;  // the learned rows under one name per run
  renamed.reserve(a.runs.size() * a.test_sources.size());
  if (const auto runs = find_runs(a, a.default_history, true); !runs.empty())
    for (const AblationRun* r = runs.front(); const auto& s : a.test_sources)
      if (r->tests.count(s)) {
        renamed.push_back(r->tests.at(s));
        renamed.back().scorer = "learned (H=" + std::to_string(r->history) + ", trainer seed " + std::to_string(r->seed) + ")";
        rows.push_back(&renamed.back());
      }
  for (const auto& [name, by_source] : a.baselines)
    for (const auto& s : a.test_sources)
      if (by_source.count(s)) rows.push_back(&by_source.at(s));
  os << eval_table_markdown(rows);

  os << "\n## Training runs\n\nThe model of each run is the epoch with the lowest validation MAE.\n\n"
        "| run | history | modes | train episodes | train frames | validation frames | epochs | best epoch | "
        "final loss | best validation MAE | samples/s | minutes | peak MB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const AblationRun& r : a.runs)
    os << "| " << r.name << " | " << r.history << " | "
       << (r.failures ? (r.per_mode > 0 ? "all, " + std::to_string(r.per_mode) + " per mode" : std::string("all")) : "success")
       << " | "
       << r.data.train_episodes << " | " << r.data.train_frames << " | " << r.data.validation_frames << " | "
       << r.training.epochs_done << " | " << r.training.best_epoch << " | "
       << number(r.training.epoch_loss.empty() ? -1 : r.training.epoch_loss.back(), 5) << " | "
       << number(r.training.best_epoch > 0 ? r.training.epoch_val_mae[static_cast<size_t>(r.training.best_epoch - 1)] : -1)
       << " | "
       << static_cast<long>(r.training.samples_per_second) << " | " << number(r.training.seconds / 60.0, 1) << " | "
       << static_cast<long>(r.peak_rss_mb) << " |\n";
  return os.str();
}

std::string ablation_json(const Ablation& a) {
  Json j;
  j["train_dataset"] = a.train_dataset;
  j["train_source"] = a.train_source;
  j["test_seed"] = a.test_seed;
  Json runs = Json::array();
  for (const AblationRun& r : a.runs) {
    Json mae = Json::object(), interval = Json::object(), paired = Json::object();
    const std::string in = a.test_sources.empty() ? a.train_source : a.test_sources.front();
    for (const auto& [src, report] : r.tests) {
      mae[src] = report.mae.at("all");
      const auto all = report.mae_interval.find("all");
      const Interval i = all == report.mae_interval.end() ? Interval{} : all->second.at("all");
      interval[src] = Json::array({i.low, i.high});
      if (src == in || !r.tests.count(in)) continue;
      const PairedDifference d = paired_mae_difference(r.tests.at(in), report);
      paired[src] = {{"pairs", d.pairs}, {"difference", d.difference},
                     {"interval", Json::array({d.interval.low, d.interval.high})}};
    }
    runs.push_back(Json{{"name", r.name}, {"history", r.history}, {"failures", r.failures}, {"per_mode", r.per_mode},
                        {"trainer_seed", r.seed},
                        {"train_episodes", r.data.train_episodes}, {"train_frames", r.data.train_frames},
                        {"epochs", r.training.epochs_done}, {"samples_per_second", r.training.samples_per_second},
                        {"seconds", r.training.seconds}, {"peak_rss_mb", r.peak_rss_mb}, {"mae", mae},
                        {"mae_interval", interval}, {"paired_with_in_source", paired}});
  }
  j["runs"] = runs;
  Json baselines = Json::object();
  for (const auto& [name, by_source] : a.baselines)
    for (const auto& [src, report] : by_source) baselines[name][src] = report.mae.at("all").at("all");
  j["baselines"] = baselines;
  return json_text(j, 2) + "\n";
}

}  // namespace densereward
