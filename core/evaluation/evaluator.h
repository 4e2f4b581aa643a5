// Scores a dataset with a scorer and measures it: MAE overall, per source and per failure mode
// (the paper's Table 1 shape), VOC (Spearman correlation of predictions with time on successful
// episodes) and Pearson r per episode; MAE and VOC with 95% bootstrap intervals over episodes. Frames a scorer fails on are counted and left out of the
// means, never turned into zeros.
#pragma once

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "core/common/statistics.h"
#include "core/dataset/episode_split.h"
#include "core/dataset/hdf5_reader.h"
#include "densereward/scorer.h"

namespace densereward {

struct EvalOptions {
  std::string camera = "exterior";
  std::string split = "all";  // all | train | test
  std::uint64_t split_seed = 0;
  double test_fraction = 0.2;
  [[nodiscard]] SplitOptions split_options() const { return {split, split_seed, test_fraction}; }
};


struct EpisodeScore {
  int index = 0;
  std::uint64_t seed = 0;  // the episode's scene: the same seed on another engine is the same scene
  std::string mode, source;
  std::vector<double> predicted;  // NaN where the scorer failed
  std::vector<double> labels;
  int errors = 0;
  // NaN where there is nothing to measure: no frame scored (mae, pearson), not a success or fewer
  // than two frames scored (voc). Printed "n/a", written null in JSON.
  double mae = kNotMeasured, pearson = kNotMeasured, voc = kNotMeasured;
};

struct EvalReport {
  std::string scorer;
  std::vector<EpisodeScore> episodes;
  // MAE by source then by mode ("all" for the overall column/row); kNotMeasured over no frames.
  std::map<std::string, std::map<std::string, double>> mae;
  std::map<std::string, std::map<std::string, long>> frames;
  long errors = 0;
  double voc = kNotMeasured;  // mean over success episodes
  int voc_episodes = 0;
  double pearson = kNotMeasured;  // mean over the episodes with a Pearson r
  std::map<std::string, int> error_reasons;
  // 95% percentile bootstrap intervals over episodes (bootstrap_interval: a cell's episodes
  // resampled with replacement, the MAE over their frames), as `mae`; not measured below two episodes.
  std::map<std::string, std::map<std::string, Interval>> mae_interval;
  // The overall MAE of a source over every episode but the exploration source's (mode "explore",
  // the easiest frames), with its interval; only for sources that have exploration episodes.
  std::map<std::string, double> mae_without_explore;
  std::map<std::string, Interval> mae_without_explore_interval;
  Interval voc_interval;  // of the mean VOC, over the success episodes
  // The kNN reference (knn_reference.h) for the scorer's history, per mode and "all"; empty: not estimated.
  std::map<std::string, double> knn_reference;
  // Damaged episodes left out (a reader that skips them): found at loading, or when their frames
  // were read. Never counted in any figure.
  std::vector<DamagedEpisode> skipped;

  // No frame was scored: the report measured nothing (`eval` and `ablate` fail the run).
  [[nodiscard]] bool scored_nothing() const {
    const auto all = frames.find("all");
    return all == frames.end() || all->second.count("all") == 0 || all->second.at("all") == 0;
  }
  // "scorer 'NAME' scored none of the N frames (first reason: ...)"
  [[nodiscard]] std::string scored_nothing_text() const;
};

EvalReport evaluate(const DatasetReader& data, Scorer& scorer, const std::string& scorer_name,
                    const EvalOptions& options);

// One scorer on the same scenes of two test sets (another engine, another appearance): the
// episodes of `other` and `base` with the same seed and mode are pairs, and the difference is
// MAE(other) - MAE(base), each over the frames of its side of the pairs, with a 95% bootstrap
// interval resampling the pairs. Unmeasured (pairs 0) where no episode pairs up.
struct PairedDifference {
  int pairs = 0;
  double difference = kNotMeasured;
  Interval interval;
};
PairedDifference paired_mae_difference(const EvalReport& base, const EvalReport& other);

// Table 1 shaped Markdown, a per-episode CSV and JSON.
std::string eval_markdown(const EvalReport& r);
std::string eval_csv(const EvalReport& r);
// One Markdown table over several evaluations (scorers, datasets): a row per report and source,
// MAE overall and per failure mode, VOC, frames and errors.
std::string eval_table_markdown(const std::vector<const EvalReport*>& reports);
std::string eval_json(const EvalReport& r);
// The report's 95% bootstrap intervals as a Markdown table: a row per source, the overall MAE, the
// MAE without exploration episodes (where there are any), each mode's MAE and the VOC.
std::string eval_interval_markdown(const EvalReport& r);
// PNG of predicted vs labelled reward of one episode.
void write_eval_plot(const std::string& path, const EpisodeScore& e, const std::string& scorer);

}  // namespace densereward
