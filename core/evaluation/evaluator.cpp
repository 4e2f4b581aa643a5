#include "core/evaluation/evaluator.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "core/common/errors.h"
#include "core/common/image_file.h"
#include "core/common/json.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

// An episode's summed absolute error and the frames it is over.
struct EpisodeError {
  double error = 0;
  long frames = 0;
};
// The MAE over the frames of the episodes picked (with repeats); kNotMeasured over no frame.
double mae_of(const std::vector<EpisodeError>& eps, const std::vector<std::size_t>& pick) {
  double error = 0;
  long frames = 0;
  for (std::size_t i : pick) {
    error += eps[i].error;
    frames += eps[i].frames;
  }
  return frames ? error / static_cast<double>(frames) : kNotMeasured;
}
// An episode's summed error over the frames it scored.
EpisodeError episode_error(const EpisodeScore& e) {
  const long n = static_cast<long>(std::count_if(e.predicted.begin(), e.predicted.end(),
                                                 [](double p) { return !std::isnan(p); }));
  return {n ? e.mae * static_cast<double>(n) : 0.0, n};
}

Interval mae_interval(const std::vector<EpisodeError>& eps) {
  return bootstrap_interval(eps.size(), [&](const std::vector<std::size_t>& pick) { return mae_of(eps, pick); });
}

// EvalReport's intervals, from its episodes: every MAE cell over the episodes that fill it (with a
// frame scored), the MAE without the exploration source, and the mean VOC over the success episodes.
void add_intervals(EvalReport& r) {
  std::map<std::string, std::map<std::string, std::vector<EpisodeError>>> cells;
  std::map<std::string, std::vector<EpisodeError>> without_explore;
  std::set<std::string> explored;
  std::vector<double> vocs;
  for (const EpisodeScore& e : r.episodes) {
    if (!std::isnan(e.voc)) vocs.push_back(e.voc);
    const EpisodeError err = episode_error(e);
    if (!err.frames) continue;
    for (const std::string& src : {e.source, std::string("all")}) {
      for (const std::string& mode : {e.mode, std::string("all")}) cells[src][mode].push_back(err);
      if (e.mode == "explore") explored.insert(src);
      else without_explore[src].push_back(err);
    }
  }
  for (const auto& [src, modes] : cells)
    for (const auto& [mode, eps] : modes) r.mae_interval[src][mode] = mae_interval(eps);
  for (const std::string& src : explored) {
    const std::vector<EpisodeError>& eps = without_explore[src];
    std::vector<std::size_t> all(eps.size());
    std::iota(all.begin(), all.end(), 0);
    r.mae_without_explore[src] = mae_of(eps, all);
    r.mae_without_explore_interval[src] = mae_interval(eps);
  }
  r.voc_interval = bootstrap_interval(vocs.size(), [&](const std::vector<std::size_t>& pick) {
    double s = 0;
    for (std::size_t i : pick) s += vocs[i];
    return s / static_cast<double>(pick.size());
  });
}

Json interval_json(const Interval& i) { return Json::array({i.low, i.high}); }


}  // namespace

PairedDifference paired_mae_difference(const EvalReport& base, const EvalReport& other) {
  std::map<std::pair<std::uint64_t, std::string>, EpisodeError> by_scene;
  for (const EpisodeScore& e : base.episodes)
    if (const EpisodeError err = episode_error(e); err.frames) by_scene[{e.seed, e.mode}] = err;
  std::vector<EpisodeError> a, b;
  for (const EpisodeScore& e : other.episodes) {
    const EpisodeError err = episode_error(e);
    const auto it = by_scene.find({e.seed, e.mode});
    if (!err.frames || it == by_scene.end()) continue;
    a.push_back(it->second);
    b.push_back(err);
  }
  PairedDifference d;
  d.pairs = static_cast<int>(a.size());
  if (a.empty()) return d;
  const auto difference = [&](const std::vector<std::size_t>& pick) { return mae_of(b, pick) - mae_of(a, pick); };
  std::vector<std::size_t> all(a.size());
  std::iota(all.begin(), all.end(), 0);
  d.difference = difference(all);
  d.interval = bootstrap_interval(a.size(), difference);
  return d;
}

EvalReport evaluate(const DatasetReader& data, Scorer& scorer, const std::string& name, const EvalOptions& o) {
  EvalReport report;
  report.scorer = name;
  const std::vector<int> chosen = split_indices(data, o.split_options());
  const std::set<int> wanted(chosen.begin(), chosen.end());
  const int H = std::max(0, scorer.history_length());
  const double stride = scorer.history_stride();
  // The scorer's cameras, or the one chosen; the first is the one `current` and `history` hold.
  std::vector<std::string> cameras = scorer.cameras();
  if (cameras.empty()) cameras.push_back(o.camera);
  std::map<std::string, std::map<std::string, double>> sum;
  double voc_sum = 0, pearson_sum = 0;
  int pearson_episodes = 0;
  report.skipped = data.damaged();
  // A scorer that reads no images (an oracle, a baseline) is given empty frames: nothing is decoded,
  // and damaged camera frames do not stop it.
  const bool reads_images = scorer.needs_images();
  for (const EpisodeSummary& e : data.episodes()) {
    if (!wanted.count(e.index)) continue;
    std::vector<std::vector<Image>> views;
    try {
      for (const std::string& camera : cameras) {
        if (!reads_images) {
          views.emplace_back(static_cast<size_t>(e.frames));
          continue;
        }
        if (std::find(e.cameras.begin(), e.cameras.end(), camera) == e.cameras.end())
          throw ConfigError("episode " + e.group + " has no camera '" + camera + "' (" +
                            (scorer.cameras().empty() ? "--camera" : "the scorer's cameras") + "); it has: " +
                            [&] { std::string s; for (const auto& c : e.cameras) s += (s.empty() ? "" : ", ") + c; return s; }());
        views.push_back(data.images(e, camera));
      }
    } catch (const DamagedEpisodeError& d) {
      if (!data.skips_damaged()) throw;
      report.skipped.push_back(d.damage);
      continue;
    }
    const std::vector<Image>& frames = views[0];
    const std::vector<double> times = frame_times(frames.size(), e.frame_dt);
    std::vector<PrivilegedFrame> privileged(frames.size());
    std::vector<ScoreInput> inputs(frames.size());
    for (size_t t = 0; t < frames.size(); ++t) {
      PrivilegedFrame& p = privileged[t];
      p.reward_label = e.rewards[t];
      p.progress = e.progress[t];
      if (t < e.ee_positions.size() && t < e.object_positions.size())
        p.ee_object_distance = (e.ee_positions[t] - e.object_positions[t]).norm();
      ScoreInput& in = inputs[t];
      in.instruction = e.instruction;
      const std::vector<size_t> past = history_frames(times, t, H, stride);
      for (size_t i : past) in.history.push_back(frames[i].view());
      in.current = frames[t].view();
      for (size_t c = 1; c < views.size(); ++c) {
        CameraFrames& more = in.more.emplace_back();
        for (size_t i : past) more.history.push_back(views[c][i].view());
        more.current = views[c][t].view();
      }
      in.frame_index = static_cast<int>(t);
      in.episode_length = static_cast<int>(frames.size());
      in.privileged = &p;
    }
    const std::vector<Result<double>> scores = scorer.score_batch(inputs);
    EpisodeScore s;
    s.index = e.index;
    s.seed = e.seed;
    s.mode = e.failure_mode;
    s.source = e.source;
    std::vector<double> good_pred, good_label;
    double abs_sum = 0;
    for (size_t t = 0; t < scores.size(); ++t) {
      s.labels.push_back(e.rewards[t]);
      if (!scores[t]) {
        ++s.errors;
        ++report.error_reasons[scores[t].message()];
        s.predicted.push_back(std::nan(""));
        continue;
      }
      const double v = *scores[t];
      s.predicted.push_back(v);
      good_pred.push_back(v);
      good_label.push_back(e.rewards[t]);
      abs_sum += std::abs(v - e.rewards[t]);
    }
    const long n = static_cast<long>(good_pred.size());
    if (n) {
      s.mae = abs_sum / static_cast<double>(n);
      s.pearson = pearson(good_pred, good_label);
      if (!std::isnan(s.pearson)) {
        pearson_sum += s.pearson;
        ++pearson_episodes;
      }
    }
    if (e.failure_mode == "success" && n > 1) {
      s.voc = value_order_correlation(good_pred);
      if (!std::isnan(s.voc)) {
        voc_sum += s.voc;
        ++report.voc_episodes;
      }
    }
    report.errors += s.errors;
    for (const std::string& src : {e.source, std::string("all")})
      for (const std::string& mode : {e.failure_mode, std::string("all")}) {
        sum[src][mode] += abs_sum;
        report.frames[src][mode] += n;
      }
    report.episodes.push_back(std::move(s));
  }
  for (const auto& [src, modes] : sum)
    for (const auto& [mode, total] : modes) {
      const long n = report.frames[src][mode];
      report.mae[src][mode] = n ? total / static_cast<double>(n) : kNotMeasured;
    }
  if (report.voc_episodes) report.voc = voc_sum / report.voc_episodes;
  if (pearson_episodes) report.pearson = pearson_sum / static_cast<double>(pearson_episodes);
  add_intervals(report);
  return report;
}

std::string EvalReport::scored_nothing_text() const {
  std::string s = "scorer '" + scorer + "' scored none of the " + std::to_string(errors) + " frames";
  if (!error_reasons.empty()) s += " (first reason: " + error_reasons.begin()->first + ")";
  return s;
}

std::string eval_table_markdown(const std::vector<const EvalReport*>& reports) {
  std::set<std::string> modes;
  for (const EvalReport* r : reports)
    for (const auto& [src, m] : r->mae)
      for (const auto& [mode, v] : m)
        if (mode != "all") modes.insert(mode);
  std::ostringstream os;
  os << "| scorer | source | overall";
  for (const auto& m : modes) os << " | " << m;
  os << " | VOC | frames | errors | scored |\n|---|---|---";
  for (size_t i = 0; i < modes.size(); ++i) os << "|---";
  os << "|---|---|---|---|\n";
  for (const EvalReport* r : reports)
    for (const auto& [src, m] : r->mae) {
      if (src == "all" && r->mae.size() == 2) continue;  // one source: its row is the overall row
      os << "| " << r->scorer << " | " << src << " | " << metric_text(m.at("all"));
      for (const auto& mode : modes) {
        auto it = m.find(mode);
        if (it == m.end()) os << " | –";
        else os << " | " << metric_text(it->second);
      }
      long errors = 0;
      for (const auto& e : r->episodes)
        if (src == "all" || e.source == src) errors += e.errors;
      // The share of frames the MAE is over (the rest failed to score).
      const long scored = r->frames.at(src).at("all");
      const double share = scored + errors ? 100.0 * static_cast<double>(scored) / static_cast<double>(scored + errors)
                                           : kNotMeasured;
      os << " | " << metric_text(r->voc) << " | " << scored << " | " << errors << " | "
         << (std::isnan(share) ? "n/a" : metric_text(share, 1) + "%") << " |\n";
    }
  return os.str();
}

std::string eval_interval_markdown(const EvalReport& r) {
  if (r.mae_interval.empty()) return "n/a: no frame was scored.\n";
  std::set<std::string> modes;
  for (const auto& [src, m] : r.mae_interval)
    for (const auto& [mode, i] : m)
      if (mode != "all") modes.insert(mode);
  const bool explore = !r.mae_without_explore.empty();
  std::ostringstream os;
  os << "| source | overall" << (explore ? " | without explore" : "");
  for (const auto& m : modes) os << " | " << m;
  os << " | VOC |\n|---|---" << (explore ? "|---" : "");
  for (size_t i = 0; i < modes.size(); ++i) os << "|---";
  os << "|---|\n";
  const bool one_source = r.mae_interval.size() == 2;
  for (const auto& [src, m] : r.mae_interval) {
    if (src == "all" && one_source) continue;  // one source: its row is the overall row
    os << "| " << src << " | " << interval_text(m.at("all"));
    if (explore) {
      const auto it = r.mae_without_explore.find(src);
      os << " | "
         << (it == r.mae_without_explore.end()
                 ? "–"
                 : metric_text(it->second) + " " + interval_text(r.mae_without_explore_interval.at(src)));
    }
    for (const auto& mode : modes) {
      const auto it = m.find(mode);
      os << " | " << (it == m.end() ? "–" : interval_text(it->second));
    }
    // VOC is over every source's success episodes: on the overall row.
    os << " | " << (src == "all" || one_source ? interval_text(r.voc_interval) : "–") << " |\n";
  }
  return os.str();
}

std::string eval_markdown(const EvalReport& r) {
  std::ostringstream os;
  os << "# Evaluation: " << r.scorer << "\n\nMAE per failure mode (lower is better), VOC on successful episodes "
     << "(higher is better).\n\n"
     << eval_table_markdown({&r});
  os << "\nMean Pearson r per episode: " << metric_text(r.pearson) << " over " << r.episodes.size() << " episodes; VOC over "
     << r.voc_episodes << " successful episodes.\n";
  os << "\n95% bootstrap intervals over episodes (" << BootstrapOptions{}.resamples
     << " resamples with replacement of each cell's episodes; the MAE over their frames, the mean VOC over the "
        "success episodes; n/a below two episodes):\n\n"
     << eval_interval_markdown(r);
  if (!r.knn_reference.empty()) {
    os << "\nkNN reference (a reference, not a bound: the MAE of a nearest-neighbour predictor that sees the "
          "measured progress and phase of the window's frames, blind to the rest; a model that reads more from "
          "its frames can beat it, one that reads less falls short of it; core/evaluation/knn_reference.h): "
       << metric_text(r.knn_reference.at("all")) << " overall";
    for (const auto& [mode, v] : r.knn_reference)
      if (mode != "all") os << "; " << mode << " " << metric_text(v);
    os << ".\n";
  }
  if (r.errors) {
    os << "\n" << r.errors << " frames were not scored and are left out of the MAE:\n\n";
    for (const auto& [why, n] : r.error_reasons) os << "- " << n << "x " << why << "\n";
  }
  if (!r.skipped.empty()) {
    os << "\n" << r.skipped.size() << " damaged episodes were skipped (--skip-damaged) and are in no figure:\n\n";
    for (const DamagedEpisode& d : r.skipped) os << "- " << d.where << ": " << d.what << "\n";
  }
  return os.str();
}

std::string eval_csv(const EvalReport& r) {
  std::ostringstream os;
  os << "episode,source,failure_mode,frames,errors,mae,pearson,voc\n";
  for (const auto& e : r.episodes)
    os << e.index << "," << e.source << "," << e.mode << "," << e.labels.size() << "," << e.errors << ","
       << metric_text(e.mae, 6) << "," << metric_text(e.pearson, 6) << ","
       << (e.mode == "success" ? metric_text(e.voc, 6) : "") << "\n";
  return os.str();
}

std::string eval_json(const EvalReport& r) {
  Json j;
  j["scorer"] = r.scorer;
  j["voc"] = r.voc;
  j["pearson"] = r.pearson;
  j["errors"] = r.errors;
  j["mae"] = r.mae;
  Json intervals = Json::object();
  for (const auto& [src, m] : r.mae_interval)
    for (const auto& [mode, i] : m) intervals[src][mode] = interval_json(i);
  j["mae_interval"] = intervals;
  j["voc_interval"] = interval_json(r.voc_interval);
  Json without = Json::object(), without_interval = Json::object();
  for (const auto& [src, v] : r.mae_without_explore) {
    without[src] = v;
    without_interval[src] = interval_json(r.mae_without_explore_interval.at(src));
  }
  j["mae_without_explore"] = without;
  j["mae_without_explore_interval"] = without_interval;
  j["knn_reference"] = r.knn_reference.empty() ? Json(nullptr) : Json(r.knn_reference);
  Json episodes = Json::array();
  for (const auto& e : r.episodes) {
    // Per-frame predictions (4 decimals; null where the scorer failed) for reports and plots.
    Json predicted = Json::array();
    for (double p : e.predicted) predicted.push_back(std::isnan(p) ? Json() : Json(std::round(p * 1e4) / 1e4));
    episodes.push_back(Json{{"episode", e.index}, {"source", e.source}, {"failure_mode", e.mode}, {"mae", e.mae},
                            {"pearson", e.pearson}, {"errors", e.errors}, {"voc", e.voc}, {"predicted", predicted}});
  }
  j["episodes"] = episodes;
  Json skipped = Json::array();
  for (const DamagedEpisode& d : r.skipped) skipped.push_back(Json{{"where", d.where}, {"what", d.what}});
  j["skipped_damaged"] = skipped;
  return json_text(j, 2) + "\n";
}

void write_eval_plot(const std::string& path, const EpisodeScore& e, const std::string& scorer) {
  cv::Mat c(220, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 34, right = 8, top = 18, bottom = 18;
  const int n = std::max<int>(static_cast<int>(e.labels.size()), 2);
  auto X = [&](double i) { return left + static_cast<int>((c.cols - left - right) * i / (n - 1)); };
  auto Y = [&](double v) { return top + static_cast<int>((c.rows - top - bottom) * (1.0 - v)); };
  for (double v : {0.0, 0.5, 1.0}) {
    cv::line(c, cv::Point(left, Y(v)), cv::Point(c.cols - right, Y(v)), cv::Scalar(210, 210, 210), 1);
    cv::putText(c, cv::format("%.1f", v), cv::Point(4, Y(v) + 4), cv::FONT_HERSHEY_PLAIN, 0.8, cv::Scalar(80, 80, 80), 1);
  }
  for (size_t t = 1; t < e.labels.size(); ++t) {
    cv::line(c, cv::Point(X(t - 1.0), Y(e.labels[t - 1])), cv::Point(X(static_cast<double>(t)), Y(e.labels[t])),
             cv::Scalar(140, 60, 20), 2, cv::LINE_AA);
    if (!std::isnan(e.predicted[t - 1]) && !std::isnan(e.predicted[t]))
      cv::line(c, cv::Point(X(t - 1.0), Y(e.predicted[t - 1])), cv::Point(X(static_cast<double>(t)), Y(e.predicted[t])),
               cv::Scalar(40, 140, 240), 1, cv::LINE_AA);
  }
  cv::putText(c, cv::format("demo_%d %s: label (blue, thick), %s (orange); MAE %s", e.index, e.mode.c_str(),
                            scorer.c_str(), metric_text(e.mae).c_str()),
              cv::Point(left, 12), cv::FONT_HERSHEY_PLAIN, 0.8, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  write_image(path, c);
}

}  // namespace densereward
