#include "core/workflows/mpc.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <thread>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/common/seed_hash.h"
#include "core/common/statistics.h"
#include "core/dataset/candidate_groups.h"
#include "core/episode/episode_options.h"
#include "core/episode/task_outcome.h"
#include "core/workflows/train.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

// The executed steps with the 28 candidate scores as bars below the image (chosen one marked).
void write_mpc_video(const fs::path& path, const MpcEpisode& ep, const std::string& scorer) {
  if (ep.frames.empty()) return;
  const int w = ep.frames[0].width, h = ep.frames[0].height, bars = 90;
  cv::VideoWriter video(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), 4,
                        cv::Size(w + w % 2, h + bars));
  if (!video.isOpened()) throw RunError("cannot open video writer for '" + path.string() + "'");
  for (size_t t = 0; t < ep.frames.size(); ++t) {
    cv::Mat canvas(h + bars, w + w % 2, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(ep.frames[t].pixels.data()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    bgr.copyTo(canvas(cv::Rect(0, 0, w, h)));
    cv::putText(canvas, cv::format("%s step %zu", scorer.c_str(), t), cv::Point(4, 14), cv::FONT_HERSHEY_PLAIN, 1.0,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    if (t < ep.steps.size()) {  // the decision taken from this frame
      const MpcStep& s = ep.steps[t];
      double lo = 1e9, hi = -1e9;
      for (const auto& c : s.candidates)
        if (c.scored) {
          lo = std::min(lo, c.score);
          hi = std::max(hi, c.score);
        }
      const int n = static_cast<int>(s.candidates.size());
      const double bw = static_cast<double>(w - 8) / n;
      for (int i = 0; i < n; ++i) {
        const auto& c = s.candidates[static_cast<size_t>(i)];
        const double v = !c.scored ? 0.0 : hi > lo ? (c.score - lo) / (hi - lo) : 1.0;
        const int x = 4 + static_cast<int>(i * bw);
        cv::rectangle(canvas, cv::Point(x, h + bars - 14 - static_cast<int>(v * (bars - 28))),
                      cv::Point(x + std::max(1, static_cast<int>(bw) - 1), h + bars - 14),
                      i == s.chosen ? cv::Scalar(30, 30, 220) : cv::Scalar(160, 120, 60), cv::FILLED);
      }
      cv::putText(canvas, cv::format("chose %d, d=%.3f m", s.chosen, s.distance), cv::Point(4, h + bars - 2),
                  cv::FONT_HERSHEY_PLAIN, 0.8, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
    video.write(canvas);
  }
}

// d_min below this (m) is counted apart: the fingertip centre within an object's radius or so.
constexpr double kCloseDistance = 0.03;

// One row's outcomes over its episodes.
struct Row {
  std::map<std::string, std::vector<double>> d_min;  // per task, per episode
  double spread_sum = 0;
  long steps = 0;
  double rank_sum = 0;  // over the steps whose rank correlation is defined
  long ranked_steps = 0;
  long candidates = 0, failed = 0;  // candidates rolled out, and those the scorer failed on
  long tied_steps = 0;               // decisions among two or more candidates of the best score
  // Task outcomes: episodes with a finger contact, a grasp, a lift, a placed object, d_min < 3 cm.
  int episodes = 0, contact = 0, grasp = 0, lift = 0, placed = 0, close = 0;
  std::string first_failure;
  // A scorer that scored no candidate steered nothing: its d_min is not a measurement.
  [[nodiscard]] bool measured() const { return candidates == 0 || failed < candidates; }
  void add(const MpcEpisode& ep) {
    d_min[ep.task].push_back(ep.d_min);
    ++episodes;
    contact += ep.outcome.contact;
    grasp += ep.outcome.grasp;
    lift += ep.outcome.lift;
    placed += ep.outcome.placed;
    close += ep.d_min < kCloseDistance;
    failed += ep.failed_candidates;
    if (first_failure.empty()) first_failure = ep.first_failure;
    for (const MpcStep& s : ep.steps) {
      candidates += static_cast<long>(s.candidates.size());
      tied_steps += s.tied > 1;
      spread_sum += s.spread;
      ++steps;
      if (!std::isnan(s.rank_correlation)) {
        rank_sum += s.rank_correlation;
        ++ranked_steps;
      }
    }
  }
};

// mpc_log.csv's lines of one episode.
void log_episode(std::ostream& log, const std::string& name, const MpcEpisode& ep, int episode) {
  for (size_t k = 0; k < ep.steps.size(); ++k) {
    const MpcStep& s = ep.steps[k];
    log << name << "," << ep.task << "," << episode << "," << ep.seed << "," << k << "," << s.chosen << "," << s.tied << ","
        << (s.chosen >= 0 ? std::to_string(s.candidates[static_cast<size_t>(s.chosen)].score) : "") << "," << s.spread
        << "," << s.score_sd << "," << s.distance << "," << s.label << "," << ep.failed_candidates << ","
        << metric_text(s.rank_correlation) << "\n";
  }
}

// The mean over the tasks of every scene's d_min (episode k of every task is scene k).
std::vector<double> scene_means(const Row& row, const MpcOptions& o) {
  std::vector<double> v(static_cast<size_t>(o.episodes), 0.0);
  for (const auto& t : o.tasks)
    for (size_t e = 0; e < v.size(); ++e) v[e] += row.d_min.at(t).at(e) / static_cast<double>(o.tasks.size());
  return v;
}

// mpc.md and mpc.json from the rows. Episode k of every task starts from scene k (the same seed,
// another object), so a row's outcomes are correlated within a scene: the Avg's uncertainty is that
// over the scenes, the standard error of the mean of the scenes' averages over the tasks.
void write_tables(const fs::path& out, const MpcOptions& o, const std::vector<std::string>& scorers,
                  const std::map<std::string, Row>& table, const std::vector<std::uint64_t>& seeds,
                  const MpcRunner& runner, bool videos, MpcReport& report) {
  std::ostringstream md;
  md << std::fixed << std::setprecision(3) << "# MPC: mean d_min (m) +- sd over " << o.episodes
     << " episodes, lower is better\n\nEpisode k of every task starts from scene k; Avg +- its "
        "standard error over the "
     << o.episodes << " scenes.\n\n| scorer";
  for (const auto& t : o.tasks) md << " | " << t;
  md << " | Avg | mean score spread per step | mean rank correlation per step | candidates scored |\n|---";
  for (size_t i = 0; i <= o.tasks.size() + 3; ++i) md << "|---";
  md << "|\n";
  Json json{{"seed", o.seed}, {"episodes", o.episodes}, {"steps", o.steps}, {"workers", runner.lanes()},
            {"mpc", mpc_table().json(o)}};
  Json rows = Json::object();
  std::map<std::string, std::vector<double>> scene_avgs;
  for (const std::string& name : scorers) {
    const Row& row = table.at(name);
    md << "| " << name;
    const auto number = [&](double v) { return row.measured() && !std::isnan(v) ? Json(v) : Json(nullptr); };
    const auto cell = [&](double v) { return row.measured() ? metric_text(v) : std::string("n/a"); };
    double avg = 0;
    for (const auto& t : o.tasks) {
      const MeanSpread m = mean_spread(row.d_min.at(t));
      md << " | " << cell(m.mean) << (row.measured() && !std::isnan(m.sd) ? " +- " + metric_text(m.sd) : "");
      avg += m.mean;
      rows[name][t] = {{"mean", number(m.mean)}, {"sd", number(m.sd)},
                       {"d_min", row.measured() ? Json(row.d_min.at(t)) : Json::array()}};
    }
    avg /= static_cast<double>(o.tasks.size());
    const std::vector<double>& scene_avg = scene_avgs[name] = scene_means(row, o);
    const double avg_se = mean_spread(scene_avg).se;
    const double spread = row.steps ? row.spread_sum / static_cast<double>(row.steps) : kNotMeasured;
    const double rank = row.ranked_steps ? row.rank_sum / static_cast<double>(row.ranked_steps) : kNotMeasured;
    const double scored = row.candidates
                              ? static_cast<double>(row.candidates - row.failed) / static_cast<double>(row.candidates)
                              : kNotMeasured;
    md << " | " << cell(avg) << (row.measured() && !std::isnan(avg_se) ? " +- " + metric_text(avg_se) : "") << " | "
       << cell(spread) << " | " << cell(rank) << " | "
       << (std::isnan(scored) ? "n/a" : metric_text(100.0 * scored, 1) + "%") << " |\n";
    rows[name]["avg"] = number(avg);
    rows[name]["avg_se_scenes"] = number(avg_se);
    rows[name]["scenes"] = row.measured() ? Json(scene_avg) : Json::array();
    rows[name]["mean_spread"] = number(spread);
    rows[name]["mean_rank_correlation"] = number(rank);
    rows[name]["candidates_scored"] = std::isnan(scored) ? Json(nullptr) : Json(scored);
    if (!row.measured())
      report.unmeasured.push_back("scorer '" + name + "' scored none of the " + std::to_string(row.candidates) +
                                  " candidates (first reason: " + row.first_failure + ")");
  }
  json["rows"] = rows;
  json["scene_seeds"] = seeds;
  // The scenes one by one, so that the ones every scorer fails on can be told from noise and
  // looked at (their videos).
  md << "\nScenes: d_min averaged over the tasks" << (videos ? " (videos/SCORER_TASK_k.mp4 are scene k's episodes)" : "")
     << ".\n\n| scene | seed";
  for (const std::string& name : scorers) md << " | " << name;
  md << " |\n|---|---";
  for (size_t i = 0; i < scorers.size(); ++i) md << "|---";
  md << "|\n";
  for (int e = 0; e < o.episodes; ++e) {
    md << "| " << e << " | " << seeds[static_cast<size_t>(e)];
    for (const std::string& name : scorers)
      md << " | "
         << (table.at(name).measured() ? metric_text(scene_avgs[name][static_cast<size_t>(e)]) : std::string("n/a"));
    md << " |\n";
  }
  // What the episodes achieved of the task, by the label's tests (core/episode/task_outcome.h).
  md << "\nTask outcomes: episodes (of each row's " << o.episodes * static_cast<int>(o.tasks.size())
     << ", every task) in which a finger touched the object, the gripper closed on it, it was held "
     << metric_text(100 * TaskOutcome::kLift, 0) << " cm above its rest, it was let go in the container, and d_min fell below "
     << metric_text(100 * kCloseDistance, 0) << " cm; over " << o.steps << " steps of " << metric_text(o.action_time, 2)
     << " s (" << metric_text(o.steps * o.action_time, 1) << " s); ties: decisions among several candidates of the best "
        "score, broken at random (seeded by scene and step).\n\n| scorer | contact | grasp | lift | placed | d_min < "
     << metric_text(100 * kCloseDistance, 0) << " cm | tied decisions |\n|---|---|---|---|---|---|---|\n";
  for (const std::string& name : scorers) {
    const Row& row = table.at(name);
    const auto share = [&](int n) {
      return row.episodes ? std::to_string(n) + "/" + std::to_string(row.episodes) : std::string("n/a");
    };
    // A row whose every decision was a tie chose at random throughout (a scorer blind to the
    // candidates, such as time_linear or constant): said in its name, so it is not read as steering.
    const bool all_tied = row.steps > 0 && row.tied_steps == row.steps;
    md << "| " << name << (all_tied ? " (every decision a tie: a random choice)" : "") << " | " << share(row.contact)
       << " | " << share(row.grasp) << " | " << share(row.lift) << " | "
       << share(row.placed) << " | " << share(row.close) << " | "
       << (row.steps ? std::to_string(row.tied_steps) + "/" + std::to_string(row.steps) : std::string("n/a")) << " |\n";
    json["rows"][name]["outcomes"] = {{"episodes", row.episodes}, {"contact", row.contact}, {"grasp", row.grasp},
                                      {"lift", row.lift}, {"placed", row.placed}, {"d_min_below_3cm", row.close},
                                      {"tied_steps", row.tied_steps}, {"steps", row.steps},
                                      {"random_choice", all_tied}};
  }
  const MpcTimes& t = runner.times();
  if (t.decisions) {
    const double per = 1000.0 / t.decisions;
    md << "\nPer decision step (28 candidates on " << runner.lanes() << " lanes), wall time without the scorer: "
       << per * (t.rollout_wall + t.execute_wall) << " ms (rollouts " << per * t.rollout_wall << ", executing the chosen "
       << per * t.execute_wall << "); summed over lanes: restore " << per * t.restore << ", IK " << per * t.ik
       << ", physics " << per * t.physics << ", render " << per * t.render << ", labels " << per * t.labelling
       << "; scorer " << per * t.scorer << " ms.\n";
    json["ms_per_decision"] = {{"without_scorer", per * (t.rollout_wall + t.execute_wall)}, {"scorer", per * t.scorer}};
  } else {  // no step was decided: a time per decision is n/a, not 0
    md << "\nPer decision step: n/a (no step was decided).\n";
    json["ms_per_decision"] = nullptr;
  }
  write_file_atomic((out / "mpc.md").string(), md.str());
  write_file_atomic((out / "mpc.json").string(), json_text(json) + "\n");
  report.markdown = md.str();
}

}  // namespace

void draw_in_lane_threads() { ::setenv("LP_NUM_THREADS", "0", 0); }

OwnedLanes make_lanes(PluginRegistry& registry, const PipelineConfig& cfg, int count) {
  if (count <= 0) count = static_cast<int>(std::thread::hardware_concurrency());
  count = std::clamp(count, 1, 28);
  draw_in_lane_threads();
  const ConfigBlock& pb = cfg.require("physics");
  const ConfigBlock& rb = cfg.require("renderer");
  OwnedLanes out;
  out.video = registry.create<Renderer>(*rb.factory, rb.params);
  for (int k = 0; k < count; ++k) {
    out.physics.push_back(registry.create<PhysicsBackend>(*pb.factory, pb.params));
    out.renderers.push_back(registry.create<Renderer>(*rb.factory, rb.params));
    out.lanes.push_back({out.physics.back().get(), out.renderers.back().get()});
  }
  return out;
}

MpcReport mpc(Context& ctx, const MpcRequest& r, const Log& log) {
  if (r.scorers.empty())
    throw ConfigError("mpc needs --scorer NAME (repeatable, 'ideal' included) or --scorer-a/--scorer-b");
  // The scorers take the scorer.KEY overrides; the config the rest.
  std::vector<std::string> config_overrides;
  for (const auto& s : ctx.override_texts())
    if (s.rfind("scorer.", 0) != 0) config_overrides.push_back(s);
  PipelineConfig cfg = ctx.with_overrides(config_overrides).load(r.config);
  WorldFactory factory(cfg.world());
  const MpcOptions o = mpc_options(cfg.require("mpc").extras);
  const EpisodeOptions episode = episode_options(cfg.require("episode").extras);
  check_frame_rate(episode, factory.control_hz());
  const OwnedLanes lanes = make_lanes(ctx.registry(), cfg, o.workers);
  MpcRunner runner(factory, o, episode, lanes.lanes, lanes.video.get(), cfg.require("physics").plugin);
  // The episodes' scenes: a model must not be steered through scenes it was trained on.
  SceneSet scenes{"the MPC episodes of " + r.config + " (mpc.seed " + std::to_string(o.seed) + ")", {}, {}};
  for (int e = 0; e < o.episodes; ++e) {
    scenes.seeds.push_back(derive_seed(kMpcSeedDomain, o.seed, static_cast<std::uint64_t>(e), 0));
    scenes.episodes.push_back("episode " + std::to_string(e));
  }
  refuse_models_trained_on(ctx, scenes);
  // The plugins among the rows (the built-ins take no scorer.KEY).
  std::vector<std::string> plugins;
  for (const std::string& name : r.scorers)
    if (!mpc_builtin(name)) plugins.push_back(name);

  const fs::path out(r.out_dir);
  std::error_code ec;
  fs::create_directories(out / "videos", ec);
  if (ec) throw RunError("cannot create '" + r.out_dir + "': " + ec.message());
  std::ofstream csv(out / "mpc_log.csv");
  csv << "scorer,task,episode,seed,step,chosen,tied,score,spread,score_sd,distance,label,failed_candidates,rank_correlation\n";
  std::optional<CandidateGroupWriter> groups;
  if (!r.groups_file.empty())
    groups.emplace(r.groups_file, record_shape(o),
                   "densereward mpc " + r.config + " (mpc.seed " + std::to_string(o.seed) + ")");
  std::map<std::string, Row> table;
  for (const std::string& name : r.scorers) {
    PluginPtr<Scorer> scorer;
    const std::optional<MpcBuiltin> builtin = mpc_builtin(name);
    if (!builtin) scorer = ctx.make_scorer(name, plugins);
    Row& row = table[name];
    for (const std::string& task : o.tasks)
      for (int e = 0; e < o.episodes; ++e) {
        GroupSink sink;
        if (groups)
          sink = [&](CandidateGroup&& g) {
            g.chooser = name;
            g.episode = e;
            groups->write(g);
          };
        const MpcEpisode ep =
            runner.run(task, scenes.seeds[static_cast<size_t>(e)], scorer.get(), builtin.value_or(MpcBuiltin::kIdeal), sink);
        row.add(ep);
        log_episode(csv, name, ep, e);
        if (r.videos) write_mpc_video(out / "videos" / (name + "_" + task + "_" + std::to_string(e) + ".mp4"), ep, name);
        if (log) {
          std::ostringstream line;
          line << name << " " << task << " episode " << e << ": d_min " << std::fixed << std::setprecision(3) << ep.d_min
               << " m (start " << ep.start_distance << " m)" << (ep.stopped.empty() ? "" : "; " + ep.stopped);
          log(line.str());
        }
      }
  }
  MpcReport report;
  write_tables(out, o, r.scorers, table, scenes.seeds, runner, r.videos, report);
  if (groups) report.groups = groups->groups();
  return report;
}

}  // namespace densereward
