#include "core/workflows/explain.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/common/statistics.h"
#include "core/dataset/candidate_groups.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

// The Spearman correlation of scores with labels over the candidates that scored.
double ranking(const std::vector<float>& scores, const std::vector<float>& labels) {
  std::vector<double> s, l;
  for (size_t i = 0; i < scores.size() && i < labels.size(); ++i)
    if (std::isfinite(scores[i])) {
      s.push_back(scores[i]);
      l.push_back(labels[i]);
    }
  return spearman(s, l);
}

size_t best_label(const CandidateGroup& g) {
  return static_cast<size_t>(std::max_element(g.labels.begin(), g.labels.end()) - g.labels.begin());
}

std::string number(double v, int digits = 3) { return metric_text(v, digits); }
// A measurement in JSON: null where nothing was measured (NaN).
Json maybe(double v) { return std::isfinite(v) ? Json(v) : Json(); }

// groups.csv: a line per group.
std::string groups_csv(const CandidateGroupReader& r) {
  std::ostringstream os;
  os << "group,task,seed,episode,step,chooser,chosen,chosen_score,chosen_label,best_label,chosen_"
        "distance_m,"
        "closest_distance_m,rank_correlation\n";
  for (size_t k = 0; k < r.groups().size(); ++k) {
    const CandidateGroup& g = r.groups()[k];
    const size_t c = static_cast<size_t>(g.chosen);
    os << k << "," << g.task << "," << g.seed << "," << g.episode << "," << g.step << ","
       << g.chooser << "," << g.chosen << "," << number(g.scores.at(c), 4) << ","
       << number(g.labels.at(c), 4) << "," << number(g.labels[best_label(g)], 4) << ","
       << number(g.distances.at(c), 4) << ","
       << number(*std::min_element(g.distances.begin(), g.distances.end()), 4) << ","
       << number(ranking(g.scores, g.labels)) << "\n";
  }
  return os.str();
}

// explain.md's first part: a row per episode (chooser, task, scene), its rank correlation step by
// step.
std::string episodes_markdown(const CandidateGroupReader& r) {
  struct Row {
    std::map<int, std::pair<double, double>> steps;  // step -> rank correlation, distance after it
    std::uint64_t seed = 0;
  };
  // (The file keeps its groups in the order of their names, group_10 before group_2: sorted here by
  // step.)
  std::map<std::tuple<std::string, std::string, int>, Row> rows;
  for (const CandidateGroup& g : r.groups()) {
    Row& row = rows[{g.chooser, g.task, g.episode}];
    row.seed = g.seed;
    row.steps[g.step] = {ranking(g.scores, g.labels),
                         g.distances.at(static_cast<size_t>(g.chosen))};
  }
  std::ostringstream os;
  os << "# Candidate groups of " << r.path() << "\n\n"
     << r.groups().size() << " groups (" << r.shape().describe() << "), recorded by " << r.source()
     << ".\n\n"
     << "The rank correlation of a step is the Spearman correlation of the chooser's scores of its "
        "candidates with "
        "their labels: 1 when it orders them as the labels do, n/a when the labels or scores are "
        "all equal.\n\n"
     << "| chooser | task | episode | scene seed | steps | mean rank correlation | rank "
        "correlation per step | "
        "distance after each step (m) |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& [key, row] : rows) {
    double sum = 0;
    int n = 0;
    std::string per, dist;
    for (const auto& [step, value] : row.steps) {
      const auto [rank, distance] = value;
      if (!std::isnan(rank)) {
        sum += rank;
        ++n;
      }
      per += (per.empty() ? "" : " ") + number(rank, 2);
      dist += (dist.empty() ? "" : " ") + number(distance, 2);
    }
    os << "| " << std::get<0>(key) << " | " << std::get<1>(key) << " | " << std::get<2>(key)
       << " | " << row.seed << " | " << row.steps.size() << " | "
       << number(n ? sum / n : kNotMeasured, 2) << " | " << per << " | " << dist << " |\n";
  }
  return os.str();
}

// The file's frame index of camera `camera`'s frame `j` (history oldest first, current last).
size_t frame_slot(const GroupShape& shape, size_t camera, int j) {
  return camera * static_cast<size_t>(shape.history + 1) + static_cast<size_t>(j);
}

// The scorer's input of each of group g's candidates, from its frames (the file's `shape`) of
// the cameras the scorer sees (indices into the file's cameras, in the scorer's order);
// `privileged` keeps what the inputs point to.
std::vector<ScoreInput> candidate_inputs(const CandidateGroup& g,
                                         const std::vector<std::vector<Image>>& frames,
                                         const GroupShape& shape,
                                         const std::vector<size_t>& cameras,
                                         std::vector<PrivilegedFrame>& privileged) {
  privileged.assign(frames.size(), PrivilegedFrame{});
  std::vector<ScoreInput> inputs(frames.size());
  for (size_t c = 0; c < frames.size(); ++c) {
    privileged[c].reward_label = g.labels[c];
    privileged[c].ee_object_distance = g.distances[c];
    ScoreInput& in = inputs[c];
    in.instruction = g.instruction;
    in.frame_index = g.frame_index;
    in.episode_length = g.episode_length;
    in.privileged = &privileged[c];
    for (size_t v = 0; v < cameras.size(); ++v) {
      std::vector<ImageView> history;
      for (int j = 0; j < shape.history; ++j)
        history.push_back(frames[c][frame_slot(shape, cameras[v], j)].view());
      const ImageView current = frames[c][frame_slot(shape, cameras[v], shape.history)].view();
      if (v == 0) {
        in.history = history;
        in.current = current;
      } else {
        in.more.push_back({history, current});
      }
    }
  }
  return inputs;
}

// The scorer explain draws maps of, and where its cameras are in the file: their indices into the
// file's cameras and their names, in the scorer's order. Refuses a scorer that reads no images or
// sees cameras or a history the file does not hold, and a patch larger than the frames.
struct Viewer {
  PluginPtr<Scorer> scorer;
  std::vector<size_t> cameras;
  std::vector<std::string> camera_names;
};

Viewer viewer(Context& ctx, const ExplainOptions& o, const GroupShape& shape) {
  Viewer v;
  v.scorer = ctx.make_scorer(o.scorer);
  if (!v.scorer->needs_images())
    throw ConfigError("scorer '" + o.scorer +
                      "' reads no images: hiding parts of them cannot change its score");
  std::vector<std::string> names = v.scorer->cameras();
  if (names.empty()) names.push_back(shape.cameras.front());
  for (const std::string& n : names) {
    const auto at = std::find(shape.cameras.begin(), shape.cameras.end(), n);
    if (at == shape.cameras.end())
      throw ConfigError("scorer '" + o.scorer + "' sees camera '" + n + "'; '" + o.groups_file +
                        "' holds " + shape.describe());
    v.cameras.push_back(static_cast<size_t>(at - shape.cameras.begin()));
    v.camera_names.push_back(n);
  }
  if (v.scorer->history_length() != shape.history ||
      std::abs(v.scorer->history_stride() - shape.history_stride) > 1e-9)
    throw ConfigError("'" + o.groups_file + "': its groups hold " + shape.describe() +
                      "; scorer '" + o.scorer + "' sees history " +
                      std::to_string(v.scorer->history_length()) + ", stride " +
                      number(v.scorer->history_stride(), 3) + " s");
  patch_corners(shape.size, o.occlusion.patch, o.occlusion.stride);  // throws when they do not fit
  return v;
}

// The groups asked for are in the file, and --group comes with --scorer.
void check_request(const ExplainOptions& o, size_t count) {
  for (int k : o.groups)
    if (k < 0 || static_cast<size_t>(k) >= count)
      throw ConfigError("--group " + std::to_string(k) + ": '" + o.groups_file + "' holds " +
                        (count == 0 ? std::string("no groups")
                                    : "groups 0.." + std::to_string(count - 1) + " (" +
                                          std::to_string(count) + ")"));
  if (!o.groups.empty() && o.scorer.empty())
    throw ConfigError("--group needs --scorer: the scorer whose maps to draw");
  if (o.groups.empty() && !o.scorer.empty())
    throw ConfigError(
        "--scorer needs --group: the groups (groups.csv lists them) to score again and map");
}

// One group scored again: the inputs, each candidate's score (NaN where it failed) and the
// candidates to draw, each with why (the chosen one, the scorer's favourite, the best by label;
// once each).
// (Filled in place and never copied: its inputs point into its own frames.)
struct Rescored {
  std::vector<std::vector<Image>> frames;   // the inputs' views point into these
  std::vector<PrivilegedFrame> privileged;  // and these
  std::vector<ScoreInput> inputs;
  std::vector<Result<double>> results;
  std::vector<float> scores;
  std::vector<std::pair<size_t, std::string>> drawn;
};

void rescore(const CandidateGroupReader& reader, int k, const Viewer& v,
             const std::string& scorer_name, Rescored& r) {
  const CandidateGroup& g = reader.groups()[static_cast<size_t>(k)];
  r.frames = reader.frames(static_cast<size_t>(k));
  const size_t K = r.frames.size();
  r.inputs = candidate_inputs(g, r.frames, reader.shape(), v.cameras, r.privileged);
  r.results = v.scorer->score_batch(r.inputs);
  r.scores.assign(K, std::nanf(""));
  std::string first_failure;
  for (size_t c = 0; c < K && c < r.results.size(); ++c) {
    if (r.results[c]) {
      r.scores[c] = static_cast<float>(*r.results[c]);
    } else if (first_failure.empty()) {
      first_failure = r.results[c].message();
    }
  }
  if (std::none_of(r.scores.begin(), r.scores.end(), [](float s) { return std::isfinite(s); }))
    throw RunError("scorer '" + scorer_name + "' scored none of group " + std::to_string(k) +
                   "'s " + std::to_string(K) + " candidates (first reason: " + first_failure + ")");
  size_t preferred = 0;
  for (size_t c = 0; c < K; ++c)
    if (std::isfinite(r.scores[c]) &&
        (!std::isfinite(r.scores[preferred]) || r.scores[c] > r.scores[preferred]))
      preferred = c;
  r.drawn = {{static_cast<size_t>(g.chosen), "chosen by " + g.chooser}};
  auto add = [&](size_t c, const std::string& why) {
    for (auto& [i, text] : r.drawn)
      if (i == c) {
        text += ", " + why;
        return;
      }
    r.drawn.emplace_back(c, why);
  };
  if (std::isfinite(r.scores[preferred])) add(preferred, scorer_name + "'s highest");
  add(best_label(g), "best label");
}

// How map m of candidate c falls on where that candidate's frame shows a body (region_share), or
// null where the recording has no region for it (files of earlier releases, a body behind the
// camera).
Json region_json(const OcclusionMap& m, const std::vector<std::vector<ImageRegion>>& regions, size_t c,
                 size_t camera) {
  if (c >= regions.size() || camera >= regions[c].size() || !regions[c][camera].known()) return Json();
  const ImageRegion& r = regions[c][camera];
  const RegionShare share = region_share(m, r.x, r.y, r.radius);
  return {{"x", r.x},
          {"y", r.y},
          {"radius", r.radius},
          {"best_rank", share.best_rank > 0 ? Json(share.best_rank) : Json()},
          {"patches", share.patches},
          {"scored_patches", share.scored},
          {"positive_share", maybe(share.positive_share)}};
}

// The occlusion maps of the drawn candidates: GROUP.png's panels and group_K.json's "maps".
Json draw_maps(const CandidateGroup& g, int k, const Viewer& v, const ExplainOptions& o,
               const Rescored& r, const std::string& picture, const Log& log) {
  std::vector<OcclusionPanel> panels;
  Json maps = Json::array();
  for (const auto& [c, why] : r.drawn) {
    if (!r.results[c]) {
      if (log)
        log("warning: group " + std::to_string(k) + " candidate " + std::to_string(c) +
            " does not score (" + r.results[c].message() + "); no map");
      continue;
    }
    const std::vector<OcclusionMap> m = occlusion_maps(*v.scorer, r.inputs[c], o.occlusion);
    OcclusionPanel p;
    std::ostringstream cap;
    cap << "candidate " << c << " (" << why << ")"
        << "; score " << number(r.scores[c]) << ", label " << number(g.labels[c]) << ", "
        << number(g.distances[c]) << " m";
    p.caption = cap.str();
    p.frames.push_back(r.inputs[c].current);
    for (const CameraFrames& more : r.inputs[c].more) p.frames.push_back(more.current);
    p.maps = m;
    panels.push_back(p);
    for (const OcclusionMap& one : m) {
      Json drop = Json::array();
      for (double d : one.drop) drop.push_back(maybe(d));
      const int s = one.strongest();
      maps.push_back(
          {{"candidate", c},
           {"why", why},
           {"camera", v.camera_names[static_cast<size_t>(one.camera)]},
           {"base", one.base},
           {"patch", one.patch},
           {"xs", one.xs},
           {"ys", one.ys},
           {"drop", drop},
           {"failed", one.failed},
           {"object_region", region_json(one, g.object_regions, c, v.cameras[static_cast<size_t>(one.camera)])},
           {"container_region", region_json(one, g.container_regions, c, v.cameras[static_cast<size_t>(one.camera)])},
           {"strongest", s < 0 ? Json()
                               : Json({{"x", one.xs[static_cast<size_t>(s) % one.xs.size()]},
                                       {"y", one.ys[static_cast<size_t>(s) / one.xs.size()]},
                                       {"drop", one.drop[static_cast<size_t>(s)]}})}});
    }
  }
  if (!panels.empty()) write_occlusion_picture(picture, panels, v.camera_names, o.scale);
  return maps;
}

// "rank 3 of 121, 12% of the drop" for a map's region (region_json), "n/a" without one.
std::string region_text(const Json& region) {
  if (region.is_null()) return "n/a";
  std::string rank = region["best_rank"].is_null() ? "no patch on it lowers the score" : "rank " + region["best_rank"].dump() + " of " +
                                                                             region["scored_patches"].dump();
  const Json& share = region["positive_share"];
  return rank + ", " + (share.is_null() ? "n/a" : number(100 * share.get<double>(), 0) + "%") + " of the drop";
}

// explain.md's section of group k: the rank correlations, a row per candidate, and where each map's
// strongest patches fall (on the object, on the container).
std::string group_markdown(const CandidateGroup& g, int k, const ExplainOptions& o,
                           const Rescored& r, const Json& maps) {
  std::ostringstream table;
  table << "\n## Group " << k << ": " << g.task << ", scene seed " << g.seed << ", episode "
        << g.episode << ", step " << g.step << "\n\n"
        << "Chosen by " << g.chooser << ": candidate " << g.chosen
        << ". Rank correlation with the labels: "
        << "the recorded scores " << number(ranking(g.scores, g.labels)) << ", " << o.scorer
        << "'s scores now " << number(ranking(r.scores, g.labels)) << ". Maps: group_" << k
        << ".png (patch " << o.occlusion.patch << " px, stride " << o.occlusion.stride
        << " px).\n\n"
        << "| candidate | label | distance (m) | recorded score (" << g.chooser
        << ") | score again (" << o.scorer << ") | |\n"
        << "|---|---|---|---|---|---|\n";
  for (size_t c = 0; c < r.scores.size(); ++c) {
    std::string mark;
    for (const auto& [i, why] : r.drawn)
      if (i == c) mark = why;
    table << "| " << c << " | " << number(g.labels[c]) << " | " << number(g.distances[c]) << " | "
          << number(g.scores[c]) << " | " << number(r.scores[c]) << " | " << mark << " |\n";
  }
  if (!maps.empty()) {
    table << "\nWhere each map's strongest patches fall: the rank of the strongest patch on the body "
             "(1: the map's strongest) and the body's share of the score's positive drop.\n\n"
          << "| candidate | camera | on the object | on the container |\n|---|---|---|---|\n";
    for (const Json& m : maps)
      table << "| " << m["candidate"].dump() << " | " << m["camera"].get<std::string>() << " | "
            << region_text(m["object_region"]) << " | " << region_text(m["container_region"]) << " |\n";
  }
  return table.str();
}

// group_K.json: the group, its rank correlations, its candidates and the maps.
Json group_json(const CandidateGroup& g, int k, const ExplainOptions& o, const Rescored& r,
                Json maps) {
  Json cands = Json::array();
  for (size_t c = 0; c < r.scores.size(); ++c)
    cands.push_back({{"candidate", c},
                     {"label", g.labels[c]},
                     {"distance", g.distances[c]},
                     {"recorded_score", maybe(g.scores[c])},
                     {"score", maybe(r.scores[c])}});
  return Json{{"groups_file", o.groups_file},
              {"group", k},
              {"task", g.task},
              {"seed", g.seed},
              {"episode", g.episode},
              {"step", g.step},
              {"chooser", g.chooser},
              {"chosen", g.chosen},
              {"scorer", o.scorer},
              {"rank_correlation_recorded", maybe(ranking(g.scores, g.labels))},
              {"rank_correlation", maybe(ranking(r.scores, g.labels))},
              {"candidates", cands},
              {"maps", std::move(maps)}};
}

}  // namespace

ExplainReport explain(Context& ctx, const ExplainOptions& o, const Log& log) {
  const CandidateGroupReader reader(o.groups_file);
  check_request(o, reader.groups().size());
  Viewer v;
  if (!o.groups.empty()) v = viewer(ctx, o, reader.shape());
  fs::create_directories(o.out);
  write_file_atomic((fs::path(o.out) / "groups.csv").string(), groups_csv(reader));
  ExplainReport report;
  report.markdown = episodes_markdown(reader);
  const std::string md_file = (fs::path(o.out) / "explain.md").string();
  // Written now and again after each group: a group that fails keeps the ones before it.
  write_file_atomic(md_file, report.markdown);
  for (int k : o.groups) {
    const CandidateGroup& g = reader.groups()[static_cast<size_t>(k)];
    Rescored r;
    rescore(reader, k, v, o.scorer, r);
    const std::string stem = (fs::path(o.out) / ("group_" + std::to_string(k))).string();
    Json maps = draw_maps(g, k, v, o, r, stem + ".png", log);
    report.markdown += group_markdown(g, k, o, r, maps);
    write_file_atomic(md_file, report.markdown);
    write_file_atomic(stem + ".json", json_text(group_json(g, k, o, r, std::move(maps)), 1) + "\n");
    if (log) log("group " + std::to_string(k) + ": wrote " + stem + ".png and " + stem + ".json");
  }
  return report;
}

}  // namespace densereward
