#include "core/evaluation/knn_reference.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <set>

#include "densereward/history.h"

namespace densereward {

KnnReference knn_reference(const DatasetReader& data, const std::vector<int>& wanted, const KnnReferenceOptions& o) {
  const std::set<int> keep(wanted.begin(), wanted.end());
  std::vector<const EpisodeSummary*> eps;
  for (const EpisodeSummary& e : data.episodes())
    if (keep.count(e.index)) eps.push_back(&e);
  KnnReference out;
  out.episodes = static_cast<int>(eps.size());
  if (eps.size() < 2) return out;

  // One row per frame: the visible state of its window, as the measured progress (a function of
  // what the frames show: distances, heights, the gripper, contacts) and the phase of each frame.
  const int per = 2 * (o.history + 1);
  std::vector<int> episode_of, scene_of;
  std::vector<float> labels;
  std::vector<const std::string*> mode_of;
  std::vector<std::vector<float>> rows;
  std::map<std::string, int> scenes;
  for (size_t k = 0; k < eps.size(); ++k) {
    const EpisodeSummary& e = *eps[k];
    const int scene = scenes.emplace(e.object + "/" + e.container, static_cast<int>(scenes.size())).first->second;
    const std::vector<double> times = frame_times(static_cast<size_t>(e.frames), e.frame_dt);
    if (e.progress.size() < static_cast<size_t>(e.frames) || e.phases.size() < static_cast<size_t>(e.frames)) continue;
    for (int t = 0; t < e.frames; ++t) {
      std::vector<size_t> window = history_frames(times, static_cast<size_t>(t), o.history, o.stride);
      window.push_back(static_cast<size_t>(t));
      std::vector<float> r;
      r.reserve(static_cast<size_t>(per));
      for (size_t i : window) {
        r.push_back(e.progress[i]);
        r.push_back(0.05f * static_cast<float>(e.phases[i]));  // a phase apart weighs as 0.05 of progress
      }
      rows.push_back(std::move(r));
      episode_of.push_back(static_cast<int>(k));
      scene_of.push_back(scene);
      labels.push_back(e.rewards[static_cast<size_t>(t)]);
      mode_of.push_back(&e.failure_mode);
    }
  }
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXf x(n, per);
  for (Eigen::Index i = 0; i < n; ++i)
    x.row(i) = Eigen::Map<const Eigen::RowVectorXf>(rows[static_cast<size_t>(i)].data(), per);
  rows.clear();

  std::map<std::string, double> sum;
  std::vector<std::pair<float, int>> near;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXf d = (x.rowwise() - x.row(i)).rowwise().squaredNorm();
    // Other episodes of the same scene kinds first; any other episode when there are none.
    for (int pass = 0; pass < 2; ++pass) {
      near.clear();
      for (Eigen::Index j = 0; j < n; ++j)
        if (episode_of[static_cast<size_t>(j)] != episode_of[static_cast<size_t>(i)] &&
            (pass == 1 || scene_of[static_cast<size_t>(j)] == scene_of[static_cast<size_t>(i)]))
          near.push_back({d[j], static_cast<int>(j)});
      if (!near.empty()) break;
    }
    const size_t k = std::min(near.size(), static_cast<size_t>(std::max(1, o.neighbours)));
    std::nth_element(near.begin(), near.begin() + static_cast<long>(k) - 1, near.end());
    std::vector<float> l;
    for (size_t m = 0; m < k; ++m) l.push_back(labels[static_cast<size_t>(near[m].second)]);
    std::nth_element(l.begin(), l.begin() + static_cast<long>(l.size() / 2), l.end());
    const double err = std::abs(static_cast<double>(l[l.size() / 2]) - labels[static_cast<size_t>(i)]);
    for (const std::string& key : {*mode_of[static_cast<size_t>(i)], std::string("all")}) {
      sum[key] += err;
      ++out.frames[key];
    }
  }
  for (const auto& [key, s] : sum) out.mae[key] = s / static_cast<double>(out.frames[key]);
  return out;
}

}  // namespace densereward
