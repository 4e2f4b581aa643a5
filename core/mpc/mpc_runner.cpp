#include "core/mpc/mpc_runner.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <thread>

#include "core/common/errors.h"
#include "core/common/seed_hash.h"
#include "core/common/statistics.h"
#include "core/common/stopwatch.h"
#include "core/scene/image_region.h"
#include "densereward/history.h"

namespace densereward {
namespace {

constexpr std::uint64_t kMpcTieDomain = 0x6d7063746965ULL;  // "mpctie": which of tied candidates is chosen

// The tracker's events of a rollout are not recorded: a candidate's label is its progress.
void ignore_event(const char*, const std::string&) {}

}  // namespace

std::optional<MpcBuiltin> mpc_builtin(const std::string& name) {
  if (name == "ideal") return MpcBuiltin::kIdeal;
  if (name == "oracle_label") return MpcBuiltin::kOracleLabel;
  if (name == "oracle_distance") return MpcBuiltin::kOracleDistance;
  return std::nullopt;
}

GroupShape record_shape(const MpcOptions& o) {
  return GroupShape{o.record_cameras, o.record_history, o.record_stride, o.record_size};
}

// One episode: a session per lane (lane 0 executes the chosen candidates), the scored cameras, and
// the timeline the scorer's history comes from.
struct MpcRunner::Episode {
  std::string task;
  std::uint64_t seed = 0;
  std::vector<ArmSession> lanes;
  std::vector<SessionTimes> lane_times_at_start;  // what starting the episode cost, left out of MpcTimes
  std::vector<CameraSpec> cams;  // scored cameras: the lanes' renderer cameras 0..views-1
  int views = 0;
  bool sees = false;             // the scorer is given images
  bool recording = false;        // the decisions' groups are kept (their image regions computed)
  int history = 0;               // history frames the scorer (or the recording) sees
  double stride = kDefaultHistoryStride;
  std::vector<ArmAction> candidates;
  std::vector<int> steps_of_frames;  // a candidate's control steps that are timeline frames (the end last)
  // The timeline: the executed past at the frame rate, each scored camera's frames.
  std::vector<double> times;
  std::vector<std::vector<Image>> frames;  // [view][frame]
  // This decision's history (indices into the extended timeline), the candidate control steps
  // rendered for it (ascending, the end last), and where the candidates' place in the timeline is.
  std::vector<size_t> picked;
  std::vector<int> render_at;
  int frame_index = 0, episode_length = 0;
  double start_distance = 0;  // TCP to object when the episode starts
  ArmSession& main() { return lanes.front(); }
};

// One candidate's motion on a lane from the decision's state, the scored cameras rendered at the
// control steps Episode::render_at.
struct MpcRunner::Rollout {
  CandidateOutcome outcome;
  double progress = 0;                     // the tracker's, unclamped
  std::vector<std::vector<Image>> images;  // [view][render_at index]
  // [view]: where its last frames show the target and the container.
  std::vector<ImageRegion> object_regions, container_regions;
};

MpcRunner::MpcRunner(const WorldFactory& factory, const MpcOptions& options, const EpisodeOptions& episode,
                     std::vector<MpcLane> lanes, Renderer* video, const std::string& physics_name)
    : factory_(factory), o_(options), episode_(episode), lanes_(std::move(lanes)), video_(video) {
  if (lanes_.empty()) throw ConfigError("mpc needs at least one physics backend and renderer");
  if (video_ == nullptr) throw ConfigError("mpc needs a renderer for the video camera");
  for (const MpcLane& l : lanes_)
    if (l.physics == nullptr || l.renderer == nullptr || l.physics->state() == nullptr)
      throw ConfigError("mpc needs a physics backend that can save and restore its full state; '" + physics_name +
                        "' cannot (PhysicsBackend::state() is null)");
}

MpcRunner::~MpcRunner() = default;

namespace {

// Renders camera `cam` of `r` at the session's last read.
void draw(Renderer& r, const ArmSession& s, int cam, Image& out, double& seconds) {
  const auto t0 = SteadyClock::now();
  if (Status st = r.render(s.reading().links, s.reading().bodies, cam, out, nullptr); !st) throw RunError(st.message());
  seconds += seconds_since(t0);
}

// Where camera `cam`'s last render by `r` shows body `index` of the session's world as last read.
ImageRegion region_of(const Renderer& r, const ArmSession& s, int cam, int index) {
  const std::optional<ImageDisc> d =
      body_in_image(r.intrinsics(cam), r.camera_pose(cam), s.world().bodies[static_cast<size_t>(index)],
                    s.reading().bodies[static_cast<size_t>(index)]);
  if (!d) return {};
  return {static_cast<float>(d->x), static_cast<float>(d->y), static_cast<float>(d->radius)};
}

}  // namespace

// The scene of the task on every lane (lane 0 started and settled, the others joined), the scored
// cameras (the scorer's, or a recording's when the scorer sees no images) on the lanes' renderers,
// and the video camera.
void MpcRunner::open(Episode& e, Scorer* scorer, bool recording) {
  e.recording = recording;
  e.lanes.reserve(lanes_.size());
  for (const MpcLane& lane : lanes_) e.lanes.emplace_back(factory_, episode_, *lane.physics);
  e.main().start(e.seed, e.task, o_.container, "mpc: the scene of task '" + e.task + "'");
  for (size_t l = 1; l < e.lanes.size(); ++l) e.lanes[l].join(e.main());
  for (const ArmSession& s : e.lanes) e.lane_times_at_start.push_back(s.times());
  const SceneInstance& scene = e.main().scene();
  auto camera = [&](const std::string& name) -> CameraSpec {
    for (const CameraSpec& c : scene.cameras)  // the config's cameras, as this episode's appearance drew them
      if (c.name == name) return c;
    throw ConfigError("mpc: no camera named '" + name + "' in 'cameras'" +
                      (name == o_.camera ? std::string(" (mpc.camera)") : " (the scorer sees it)"));
  };
  e.sees = scorer != nullptr && scorer->needs_images();
  e.history = scorer ? std::max(0, scorer->history_length()) : 0;
  e.stride = scorer ? scorer->history_stride() : kDefaultHistoryStride;
  if (e.sees) {
    std::vector<std::string> names = scorer->cameras();
    if (names.empty()) names.push_back(o_.camera);
    const int size = scorer->preferred_image_size();
    for (const std::string& n : names) {
      CameraSpec c = camera(n);
      if (size > 0) c.width = c.height = size;
      e.cams.push_back(c);
    }
  }
  if (recording) {
    const GroupShape want = record_shape(o_);
    if (e.sees) {
      GroupShape has{{}, e.history, e.stride, e.cams.empty() ? 0 : e.cams[0].width};
      for (const CameraSpec& c : e.cams) has.cameras.push_back(c.name);
      bool same = has == want;
      for (const CameraSpec& c : e.cams) same = same && c.width == c.height;
      if (!same)
        throw ConfigError("mpc --record-groups: the scorer sees " + has.describe() + "; the recording keeps " +
                          want.describe() + " (mpc.record_cameras, record_size, record_history, record_stride)");
    } else {
      for (const std::string& n : want.cameras) {
        CameraSpec c = camera(n);
        c.width = c.height = want.size;
        e.cams.push_back(c);
      }
      e.history = want.history;
      e.stride = want.history_stride;
    }
  }
  e.views = static_cast<int>(e.cams.size());
  if (e.views > 0)  // otherwise nothing is scored from images: the lanes draw nothing
    for (const MpcLane& lane : lanes_)
      if (Status s = lane.renderer->build(e.main().world(), e.cams); !s) throw RunError(s.message());
  if (Status s = video_->build(e.main().world(), {camera(o_.camera)}); !s) throw RunError(s.message());

  e.candidates = candidate_actions(o_.d, o_.action_time);
  const int action_steps = e.main().control_steps(o_.action_time);
  const int frame_every = e.main().steps_per_frame();
  for (int k = 1; k <= action_steps; ++k)
    if (k % frame_every == 0 || k == action_steps) e.steps_of_frames.push_back(k);
  e.frames.assign(static_cast<size_t>(e.views), {});
  e.times.push_back(e.main().time());
  for (int v = 0; v < e.views; ++v)
    draw(*lanes_[0].renderer, e.main(), v, e.frames[static_cast<size_t>(v)].emplace_back(), times_.render);
}

MpcEpisode MpcRunner::run(const std::string& task, std::uint64_t seed, Scorer* scorer, MpcBuiltin builtin,
                          const GroupSink& groups) {
  MpcEpisode ep;
  ep.task = task;
  ep.seed = seed;
  Episode e;
  e.task = task;
  e.seed = seed;
  open(e, scorer, static_cast<bool>(groups));
  ep.start_distance = e.start_distance =
      (e.main().reading().ee.translation() - e.main().reading().object.translation()).norm();
  ep.d_min = ep.start_distance;
  draw(*video_, e.main(), 0, ep.frames.emplace_back(), times_.render);

  for (int step = 0; step < o_.steps; ++step) {
    const ArmSession::Snapshot saved = e.main().save();
    // History by time over the timeline extended by the candidate's frames (the same for all).
    std::vector<double> times = e.times;
    for (int k : e.steps_of_frames) times.push_back(e.times.back() + k * e.main().control_dt());
    e.picked = history_frames(times, times.size() - 1, e.history, e.stride);
    // The candidate control steps whose frames the scorer sees, the end last.
    e.render_at.clear();
    for (size_t i : e.picked)
      if (i >= e.times.size()) e.render_at.push_back(e.steps_of_frames[i - e.times.size()]);
    if (e.views > 0) e.render_at.push_back(e.steps_of_frames.back());
    e.render_at.erase(std::unique(e.render_at.begin(), e.render_at.end()), e.render_at.end());
    // The candidates' place in the timeline, as a scorer's input has it: the current frame's index
    // and the episode's length in timeline frames when it runs all its steps (time_linear's T).
    e.frame_index = static_cast<int>(times.size()) - 1;
    e.episode_length = 1 + o_.steps * static_cast<int>(e.steps_of_frames.size());

    MpcStep s;
    const std::vector<Rollout> rolled = roll_out(e, saved);
    for (const Rollout& r : rolled) s.candidates.push_back(r.outcome);
    score(e, step, rolled, scorer, builtin, s, ep);
    if (groups && s.chosen >= 0) groups(group_of(e, rolled, s, step));
    if (s.chosen < 0) {
      ep.stopped = "every candidate of step " + std::to_string(step) + " failed to score (first: " + ep.first_failure + ")";
      ep.steps.push_back(std::move(s));
      break;
    }
    execute(e, saved, s, ep);
    ep.steps.push_back(std::move(s));
    ++times_.decisions;
  }
  // What the lanes' sessions spent after the start: physics, IK and the tracker's sampling.
  for (size_t l = 0; l < e.lanes.size(); ++l) {
    const SessionTimes& now = e.lanes[l].times();
    const SessionTimes& then = e.lane_times_at_start[l];
    times_.physics += now.physics - then.physics;
    times_.ik += now.ik - then.ik;
    times_.labelling += now.sampling - then.sampling;
  }
  return ep;
}

// Every candidate rolled out from `from`, lane k taking candidates k, k + L, ... at once.
std::vector<MpcRunner::Rollout> MpcRunner::roll_out(Episode& e, const ArmSession::Snapshot& from) {
  const std::vector<int>& render_at = e.render_at;
  std::vector<Rollout> rolled(e.candidates.size());
  std::vector<double> restore(lanes_.size(), 0.0), render(lanes_.size(), 0.0);
  std::vector<std::exception_ptr> errors(lanes_.size());
  const auto r0 = SteadyClock::now();
  auto work = [&](size_t lane) {
    try {
      ArmSession& session = e.lanes[lane];
      Renderer& renderer = *lanes_[lane].renderer;
      for (size_t i = lane; i < e.candidates.size(); i += lanes_.size()) {
        const auto t0 = SteadyClock::now();
        session.restore(from);
        restore[lane] += seconds_since(t0);
        Rollout& out = rolled[i];
        out.images.assign(static_cast<size_t>(e.views), {});
        size_t next = 0;
        const ArmMotion m = session.motion(e.candidates[i]);
        session.run(m, ignore_event, [&](int k) {
          if (next < render_at.size() && render_at[next] == k) {
            for (int v = 0; v < e.views; ++v) draw(renderer, session, v, out.images[static_cast<size_t>(v)].emplace_back(), render[lane]);
            ++next;
          }
        });
        if (e.recording && !render_at.empty())
          for (int v = 0; v < e.views; ++v) {  // the renderer's last render of v: the candidate's end
            out.object_regions.push_back(region_of(renderer, session, v, session.parts().object));
            out.container_regions.push_back(region_of(renderer, session, v, session.parts().container));
          }
        const ArmReading& r = session.reading();
        out.outcome.commanded = m.goal;
        out.outcome.commanded_opening = m.opening;
        out.outcome.arm = r.robot.arm_positions;
        out.outcome.opening = r.robot.gripper_opening;
        out.outcome.distance = (r.ee.translation() - r.object.translation()).norm();
        out.progress = session.tracker().progress();
        out.outcome.label = std::clamp(out.progress, 0.0, 1.0);
      }
    } catch (...) {
      errors[lane] = std::current_exception();
    }
  };
  if (lanes_.size() == 1) {
    work(0);
  } else {
    std::vector<std::thread> threads;
    for (size_t l = 0; l < lanes_.size(); ++l) threads.emplace_back(work, l);
    for (std::thread& t : threads) t.join();
  }
  times_.rollout_wall += seconds_since(r0);
  for (size_t l = 0; l < lanes_.size(); ++l) {
    times_.restore += restore[l];
    times_.render += render[l];
  }
  for (const std::exception_ptr& err : errors)
    if (err) std::rethrow_exception(err);
  return rolled;
}

namespace {

// Frame `index` of the extended timeline as a candidate sees it on view v: the executed past, then
// its own motion.
}  // namespace

const Image& MpcRunner::frame_at(const Episode& e, const Rollout& own, int v, size_t index) {
  if (index < e.times.size()) return e.frames[static_cast<size_t>(v)][index];
  const int k = e.steps_of_frames[index - e.times.size()];
  const auto at = std::find(e.render_at.begin(), e.render_at.end(), k) - e.render_at.begin();
  return own.images[static_cast<size_t>(v)][static_cast<size_t>(at)];
}

int break_tie(std::uint64_t scene_seed, int step, int tied) {
  if (tied < 1) throw RunError("break_tie: no candidate to choose from");
  return static_cast<int>(derive_seed(kMpcTieDomain, scene_seed, static_cast<std::uint64_t>(step), 0) %
                          static_cast<std::uint64_t>(tied));
}

// The candidates' scores (one batch for a scorer, with the executed history; a built-in's value
// otherwise), the best one chosen, and the spread and rank correlation of the scores.
void MpcRunner::score(Episode& e, int step, const std::vector<Rollout>& rolled, Scorer* scorer, MpcBuiltin builtin, MpcStep& s,
                      MpcEpisode& ep) {
  if (scorer) {
    std::vector<PrivilegedFrame> privileged(rolled.size());
    std::vector<ScoreInput> inputs(rolled.size());
    for (size_t i = 0; i < rolled.size(); ++i) {
      const CandidateOutcome& c = s.candidates[i];
      privileged[i].ee_object_distance = c.distance;
      privileged[i].progress = rolled[i].progress;
      privileged[i].reward_label = c.label;
      ScoreInput& in = inputs[i];
      in.instruction = e.main().scene().instruction;
      in.frame_index = e.frame_index;
      in.episode_length = e.episode_length;
      in.privileged = &privileged[i];
      for (int v = 0; e.sees && v < e.views; ++v) {  // a scorer that sees no images gets none
        std::vector<ImageView> history;
        for (size_t index : e.picked)
          history.push_back(frame_at(e, rolled[i], v, index).view());
        const ImageView current = rolled[i].images[static_cast<size_t>(v)].back().view();
        if (v == 0) {
          in.history = history;
          in.current = current;
        } else {
          in.more.push_back({history, current});
        }
      }
    }
    const auto t0 = SteadyClock::now();
    const std::vector<Result<double>> scores = scorer->score_batch(inputs);
    times_.scorer += seconds_since(t0);
    for (size_t i = 0; i < scores.size(); ++i) {
      s.candidates[i].scored = scores[i].is_ok();
      if (scores[i]) s.candidates[i].score = *scores[i];
      else if (ep.failed_candidates++ == 0) ep.first_failure = scores[i].message();
    }
  } else {
    for (CandidateOutcome& c : s.candidates) {
      c.scored = true;
      switch (builtin) {
        case MpcBuiltin::kIdeal: c.score = -c.distance; break;
        case MpcBuiltin::kOracleLabel: c.score = c.label; break;
        case MpcBuiltin::kOracleDistance:
          c.score = std::clamp(1.0 - c.distance / std::max(e.start_distance, 1e-6), 0.0, 1.0);
          break;
      }
    }
  }
  std::vector<double> scored_scores, scored_labels;
  std::vector<int> best;  // the candidates of the best score
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    const CandidateOutcome& c = s.candidates[i];
    if (!c.scored) continue;
    scored_scores.push_back(c.score);
    scored_labels.push_back(c.label);
    if (best.empty() || c.score > s.candidates[static_cast<size_t>(best[0])].score) best.clear();
    if (best.empty() || c.score == s.candidates[static_cast<size_t>(best[0])].score) best.push_back(static_cast<int>(i));
  }
  // A tie is broken at random, seeded by the scene and the step, so a scorer that gives every
  // candidate the same value (a constant) moves at random rather than always taking the first.
  s.tied = static_cast<int>(best.size());
  if (!best.empty()) s.chosen = best[static_cast<size_t>(break_tie(e.seed, step, s.tied))];
  if (!scored_scores.empty()) {
    const auto [lo, hi] = std::minmax_element(scored_scores.begin(), scored_scores.end());
    s.spread = *hi - *lo;
  }
  const MeanSpread spread = mean_spread(scored_scores);
  s.score_sd = spread.n > 1 ? spread.sd : 0.0;
  s.rank_correlation = spearman(scored_scores, scored_labels);
}

// The decision's candidates as a recording keeps them (candidate_groups.h).
CandidateGroup MpcRunner::group_of(const Episode& e, const std::vector<Rollout>& rolled, const MpcStep& s,
                                   int step) const {
  CandidateGroup g;
  g.task = e.task;
  g.instruction = e.lanes.front().scene().instruction;
  g.seed = e.seed;
  g.step = step;
  g.chosen = s.chosen;
  g.frame_index = e.frame_index;
  g.episode_length = e.episode_length;
  for (size_t i = 0; i < rolled.size(); ++i) {
    const CandidateOutcome& c = s.candidates[i];
    g.labels.push_back(static_cast<float>(c.label));
    g.distances.push_back(static_cast<float>(c.distance));
    g.scores.push_back(static_cast<float>(c.scored ? c.score : std::nan("")));
    g.object_regions.push_back(rolled[i].object_regions);
    g.container_regions.push_back(rolled[i].container_regions);
    auto& frames = g.frames.emplace_back();
    for (int v = 0; v < e.views; ++v) {
      for (size_t index : e.picked)
        frames.push_back(frame_at(e, rolled[i], v, index));
      frames.push_back(rolled[i].images[static_cast<size_t>(v)].back());
    }
  }
  return g;
}

// The chosen candidate executed from `from` on lane 0, its timeline frames recorded as it moves;
// the episode's state is where it ends.
void MpcRunner::execute(Episode& e, const ArmSession::Snapshot& from, MpcStep& s, MpcEpisode& ep) {
  const auto x0 = SteadyClock::now();
  ArmSession& main = e.main();
  main.restore(from);
  const ArmMotion m = main.motion(e.candidates[static_cast<size_t>(s.chosen)]);
  const int frame_every = main.steps_per_frame();
  const double rest_z = main.rest_pose().translation().z();
  main.run(m, ignore_event, [&](int k) {
    ep.outcome.update(main.tracker(), main.sample(), rest_z);
    if (k % frame_every != 0 && k != m.steps) return;
    e.times.push_back(main.time());
    for (int v = 0; v < e.views; ++v)
      draw(*lanes_[0].renderer, main, v, e.frames[static_cast<size_t>(v)].emplace_back(), times_.render);
  });
  s.distance = (main.reading().ee.translation() - main.reading().object.translation()).norm();
  s.label = std::clamp(main.tracker().progress(), 0.0, 1.0);
  ep.d_min = std::min(ep.d_min, s.distance);
  draw(*video_, main, 0, ep.frames.emplace_back(), times_.render);
  times_.execute_wall += seconds_since(x0);
}

}  // namespace densereward
