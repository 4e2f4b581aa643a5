#include "core/mpc/mpc_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <thread>

#include "core/common/errors.h"
#include "core/episode/contact_probe.h"
#include "core/episode/episode_tracker.h"
#include "core/episode/state_sample.h"
#include "core/evaluation/evaluator.h"

namespace densereward {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void add_times(MpcTimes& to, const MpcTimes& from) {
  to.restore += from.restore;
  to.ik += from.ik;
  to.physics += from.physics;
  to.render += from.render;
  to.labelling += from.labelling;
}

}  // namespace

std::vector<Candidate> mpc_candidates(double d) {
  std::vector<Candidate> out;
  for (int z = -1; z <= 1; ++z)
    for (int y = -1; y <= 1; ++y)
      for (int x = -1; x <= 1; ++x) out.push_back({Vec3(x * d, y * d, z * d), false});
  out.push_back({Vec3::Zero(), true});
  return out;
}

std::optional<MpcBuiltin> mpc_builtin(const std::string& name) {
  if (name == "ideal") return MpcBuiltin::kIdeal;
  if (name == "oracle_label") return MpcBuiltin::kOracleLabel;
  if (name == "oracle_distance") return MpcBuiltin::kOracleDistance;
  return std::nullopt;
}

// One episode: the world, what the lanes share, and the timeline the scorer's history comes from.
struct MpcRunner::Episode {
  Episode(const WorldFactory& f, const MpcOptions& options, const EpisodeOptions& e) : factory(f), o(options), episode(e) {}
  const WorldFactory& factory;
  const MpcOptions& o;
  const EpisodeOptions& episode;
  WorldSpec world;
  SceneInstance scene;
  int object = -1, table = -1;
  SampledBodies bodies;  // the target's and the container's names, the container's centre
  std::optional<ContactProbe> probe;
  int views = 0;             // scored cameras: the lanes' renderer cameras 0..views-1
  double control_dt = 0.01;  // seconds per control step
  int frame_every = 5;       // control steps per timeline frame
  int action_steps = 40;     // control steps per candidate
  // The timeline: the executed past at the frame rate, each scored camera's frames.
  std::vector<double> times;
  std::vector<std::vector<Image>> frames;  // [view][frame]
  // The commanded arm and gripper, and the tracker, after the executed past.
  VecX q;
  double opening = 0.08;
  std::optional<EpisodeTracker> tracker;
  bool releasing = false;

  // What a rollout measures of the lane's current state, for the tracker.
  StateSample sample(PhysicsBackend& physics, const EpisodeTracker& t, bool release) const {
    return sample_state(physics, factory.kinematics(), bodies, *probe, t.in_collision(), release);
  }
};

namespace {

// One candidate's motion on a lane from the episode's commanded state: IK, the joint-space line
// over action_time, the tracker fed every control step; the scored cameras rendered at the
// control steps `render_at` (ascending), and, with `record`, at every frame of the timeline.
struct Rollout {
  CandidateOutcome outcome;
  std::optional<EpisodeTracker> tracker;
  bool releasing = false;
  std::vector<std::vector<Image>> images;  // [view][render_at index]
  std::vector<double> recorded_times;      // with `record`: the timeline frames' times
  std::vector<std::vector<Image>> recorded;  // [view][frame]
};

}  // namespace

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

GroupShape record_shape(const MpcOptions& o) {
  return GroupShape{o.record_cameras, o.record_history, o.record_stride, o.record_size};
}

MpcEpisode MpcRunner::run(const std::string& task, std::uint64_t seed, Scorer* scorer, MpcBuiltin builtin,
                          const GroupSink& groups) {
  MpcEpisode ep;
  ep.task = task;
  ep.seed = seed;
  Episode e(factory_, o_, episode_);
  e.world = factory_.make_for(seed, task, o_.container, e.scene);
  const TrackedParts parts = tracked_parts(e.world, e.scene, "mpc: the scene of task '" + task + "'");
  e.object = parts.object;
  e.table = parts.table;
  e.bodies = parts.bodies;
  e.probe.emplace(e.world, e.object, e.table, episode_.impact_force);
  e.control_dt = factory_.timestep() * factory_.steps_per_control();
  e.frame_every = std::max(1, static_cast<int>(std::lround(1.0 / (episode_.frame_hz * e.control_dt))));
  e.action_steps = std::max(1, static_cast<int>(std::lround(o_.action_time / e.control_dt)));

  // Cameras: the scorer's (at its input size, when it says one), then the video camera.
  auto camera = [&](const std::string& name) -> CameraSpec {
    for (const CameraSpec& c : e.scene.cameras)  // the config's cameras, as this episode's appearance drew them
      if (c.name == name) return c;
    throw ConfigError("mpc: no camera named '" + name + "' in 'cameras'" +
                      (name == o_.camera ? std::string(" (mpc.camera)") : " (the scorer sees it)"));
  };
  // The scored cameras: the scorer's, or with a recording and no scorer that sees images, the
  // recording's; a scorer in a recording must see what the recording keeps.
  std::vector<CameraSpec> cams;
  const bool sees = scorer != nullptr && scorer->needs_images();
  int H = scorer ? std::max(0, scorer->history_length()) : 0;
  double stride = scorer ? scorer->history_stride() : kDefaultHistoryStride;
  if (sees) {
    std::vector<std::string> names = scorer->cameras();
    if (names.empty()) names.push_back(o_.camera);
    const int size = scorer->preferred_image_size();
    for (const std::string& n : names) {
      CameraSpec c = camera(n);
      if (size > 0) c.width = c.height = size;
      cams.push_back(c);
    }
  }
  if (groups) {
    const GroupShape want = record_shape(o_);
    if (sees) {
      GroupShape has{{}, H, stride, cams.empty() ? 0 : cams[0].width};
      for (const CameraSpec& c : cams) has.cameras.push_back(c.name);
      bool same = has == want;
      for (const CameraSpec& c : cams) same = same && c.width == c.height;
      if (!same)
        throw ConfigError("mpc --record-groups: the scorer sees " + has.describe() + "; the recording keeps " +
                          want.describe() + " (mpc.record_cameras, record_size, record_history, record_stride)");
    } else {
      for (const std::string& n : want.cameras) {
        CameraSpec c = camera(n);
        c.width = c.height = want.size;
        cams.push_back(c);
      }
      H = want.history;
      stride = want.history_stride;
    }
  }
  e.views = static_cast<int>(cams.size());
  for (const MpcLane& lane : lanes_) {
    if (Status s = lane.physics->build(e.world); !s) throw RunError(s.message());
    if (e.views == 0) continue;  // nothing is scored from images: the lanes draw nothing
    if (Status s = lane.renderer->build(e.world, cams); !s) throw RunError(s.message());
  }
  if (Status s = video_->build(e.world, {camera(o_.camera)}); !s) throw RunError(s.message());
  const RobotKinematics& kin = factory_.kinematics();
  PhysicsBackend& main = *lanes_[0].physics;
  e.q = e.world.robot.home;
  e.opening = kin.max_opening();
  main.set_joint_targets(e.q, VecX::Zero(e.q.size()));
  main.set_gripper(e.opening, episode_.grip_force);
  if (Status s = main.step(static_cast<int>(std::lround(episode_.settle_time / factory_.timestep()))); !s)
    throw RunError(s.message());
  e.probe->set_baseline(main.contacts());
  const Pose obj0 = *main.body_pose(e.scene.target);
  const Vec3 ee0 = kin.ee_pose(main.robot_state().arm_positions).translation();
  ep.start_distance = (ee0 - obj0.translation()).norm();
  ep.d_min = ep.start_distance;
  TrackerThresholds thresholds;
  thresholds.d_place = episode_.d_place;
  thresholds.lift_height = episode_.lift_height;
  TrackerStart start;
  start.object_position = obj0.translation();
  start.ee_object_distance = ep.start_distance;
  start.object_half_height = e.scene.object_half_height;
  e.tracker.emplace(thresholds, ProgressWeights{}, start);

  std::vector<Pose> links, bodies;
  auto render = [&](Renderer& r, PhysicsBackend& ph, int cam, Image& out, double& seconds) {
    const auto t0 = Clock::now();
    ph.poses(links, bodies);
    if (Status s = r.render(links, bodies, cam, out, nullptr); !s) throw RunError(s.message());
    seconds += since(t0);
  };
  e.frames.assign(static_cast<size_t>(e.views), {});
  e.times.push_back(main.time());
  for (int v = 0; v < e.views; ++v) render(*lanes_[0].renderer, main, v, e.frames[static_cast<size_t>(v)].emplace_back(), times_.render);
  render(*video_, main, 0, ep.frames.emplace_back(), times_.render);

  // One candidate's rollout on `lane` (its own pose buffers: lanes run at once).
  auto rollout = [&](MpcLane& lane, const Candidate& c, const std::vector<int>& render_at, bool record, MpcTimes& t) {
    Rollout out;
    std::vector<Pose> lane_links, lane_bodies;
    auto draw = [&](int cam, Image& img) {
      const auto t0 = Clock::now();
      lane.physics->poses(lane_links, lane_bodies);
      if (Status s = lane.renderer->render(lane_links, lane_bodies, cam, img, nullptr); !s) throw RunError(s.message());
      t.render += since(t0);
    };
    out.tracker = e.tracker;
    out.releasing = e.releasing;
    VecX goal = e.q;
    double opening = e.opening;
    if (c.toggle) {
      const bool open = e.opening > kin.max_opening() / 2;
      if (open == false && out.tracker->phase() >= Phase::kLift) out.releasing = true;  // opened on a lifted object
      opening = open ? 0.0 : kin.max_opening();
    } else {
      const auto t0 = Clock::now();
      Pose target = kin.ee_pose(e.q);
      target.translation() += c.delta;
      const auto ik = kin.solve_ik(target, e.q);
      t.ik += since(t0);
      if (ik.ok) goal = ik.q;  // an unreachable target leaves the arm where it is
    }
    out.images.assign(static_cast<size_t>(e.views), {});
    out.recorded.assign(static_cast<size_t>(e.views), {});
    size_t next_render = 0;
    const VecX from = e.q;
    const double dt = o_.action_time;
    for (int k = 1; k <= e.action_steps; ++k) {
      const auto t0 = Clock::now();
      const double f = static_cast<double>(k) / e.action_steps;
      lane.physics->set_joint_targets(from + f * (goal - from), (goal - from) / dt);
      lane.physics->set_gripper(opening, episode_.grip_force);
      if (Status s = lane.physics->step(factory_.steps_per_control()); !s) throw RunError(s.message());
      t.physics += since(t0);
      const auto t1 = Clock::now();
      out.tracker->update(e.sample(*lane.physics, *out.tracker, out.releasing), [](const char*, const std::string&) {});
      t.labelling += since(t1);
      if (next_render < render_at.size() && render_at[next_render] == k) {
        for (int v = 0; v < e.views; ++v) draw(v, out.images[static_cast<size_t>(v)].emplace_back());
        ++next_render;
      }
      if (record && (k % e.frame_every == 0 || k == e.action_steps)) {
        out.recorded_times.push_back(lane.physics->time());
        for (int v = 0; v < e.views; ++v) draw(v, out.recorded[static_cast<size_t>(v)].emplace_back());
      }
    }
    lane.physics->set_joint_targets(goal, VecX::Zero(goal.size()));
    const RobotState rs = lane.physics->robot_state();
    out.outcome.commanded = goal;
    out.outcome.commanded_opening = opening;
    out.outcome.arm = rs.arm_positions;
    out.outcome.opening = rs.gripper_opening;
    const Pose obj = *lane.physics->body_pose(e.world.bodies[static_cast<size_t>(e.object)].name);
    out.outcome.distance = (kin.ee_pose(rs.arm_positions).translation() - obj.translation()).norm();
    out.outcome.label = std::clamp(out.tracker->progress(), 0.0, 1.0);
    return out;
  };

  const std::vector<Candidate> candidates = mpc_candidates(o_.d);
  // The candidate's frame times: the timeline's frames every frame_every control steps and its end.
  std::vector<int> steps_of_frames;
  for (int k = 1; k <= e.action_steps; ++k)
    if (k % e.frame_every == 0 || k == e.action_steps) steps_of_frames.push_back(k);

  for (int step = 0; step < o_.steps; ++step) {
    const auto saved = main.state()->save();
    // History by time over the timeline extended by the candidate's frames (the same for all).
    std::vector<double> times = e.times;
    for (int k : steps_of_frames) times.push_back(e.times.back() + k * e.control_dt);
    const std::vector<size_t> picked = history_frames(times, times.size() - 1, H, stride);
    std::vector<int> render_at;  // candidate control steps whose frames the scorer sees, the end last
    for (size_t i : picked)
      if (i >= e.times.size()) render_at.push_back(steps_of_frames[i - e.times.size()]);
    if (e.views > 0) render_at.push_back(e.action_steps);
    render_at.erase(std::unique(render_at.begin(), render_at.end()), render_at.end());

    // Roll the candidates out, lane k taking candidates k, k + L, ...
    MpcStep s;
    std::vector<Rollout> rolled(candidates.size());
    std::vector<MpcTimes> lane_times(lanes_.size());
    std::vector<std::exception_ptr> errors(lanes_.size());
    const auto r0 = Clock::now();
    auto work = [&](size_t lane) {
      try {
        for (size_t i = lane; i < candidates.size(); i += lanes_.size()) {
          const auto t0 = Clock::now();
          if (Status st = lanes_[lane].physics->state()->restore(*saved); !st) throw RunError(st.message());
          lane_times[lane].restore += since(t0);
          rolled[i] = rollout(lanes_[lane], candidates[i], render_at, false, lane_times[lane]);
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
    times_.rollout_wall += since(r0);
    for (const MpcTimes& t : lane_times) add_times(times_, t);
    for (const std::exception_ptr& err : errors)
      if (err) std::rethrow_exception(err);
    for (const Rollout& r : rolled) s.candidates.push_back(r.outcome);
    // Frame `index` of the extended timeline as candidate i sees it on view v: the executed past,
    // then its own motion.
    auto frame_at = [&](size_t i, int v, size_t index) -> const Image& {
      if (index < e.times.size()) return e.frames[static_cast<size_t>(v)][index];
      const int k = steps_of_frames[index - e.times.size()];
      const auto& own = rolled[i].images[static_cast<size_t>(v)];
      return own[static_cast<size_t>(std::find(render_at.begin(), render_at.end(), k) - render_at.begin())];
    };

    // The candidates' place in the timeline, as a scorer's input has it: the current frame's index
    // and the episode's length in timeline frames when it runs all its steps (time_linear's T).
    const int frame_index = static_cast<int>(times.size()) - 1;
    const int episode_length = 1 + o_.steps * static_cast<int>(steps_of_frames.size());
    if (scorer) {  // all candidates in one batch, with the executed history
      std::vector<PrivilegedFrame> privileged(candidates.size());
      std::vector<ScoreInput> inputs(candidates.size());
      for (size_t i = 0; i < candidates.size(); ++i) {
        const CandidateOutcome& c = s.candidates[i];
        privileged[i].ee_object_distance = c.distance;
        privileged[i].progress = rolled[i].tracker->progress();
        privileged[i].reward_label = c.label;
        ScoreInput& in = inputs[i];
        in.instruction = e.scene.instruction;
        in.frame_index = frame_index;
        in.episode_length = episode_length;
        in.privileged = &privileged[i];
        for (int v = 0; sees && v < e.views; ++v) {  // a scorer that sees no images gets none
          std::vector<ImageView> history;
          for (size_t index : picked) history.push_back(frame_at(i, v, index).view());
          const ImageView current = rolled[i].images[static_cast<size_t>(v)].back().view();
          if (v == 0) {
            in.history = history;
            in.current = current;
          } else {
            in.more.push_back({history, current});
          }
        }
      }
      const auto t0 = Clock::now();
      const std::vector<Result<double>> scores = scorer->score_batch(inputs);
      times_.scorer += since(t0);
      for (size_t i = 0; i < scores.size(); ++i) {
        s.candidates[i].scored = scores[i].is_ok();
        if (scores[i]) {
          s.candidates[i].score = *scores[i];
        } else {
          if (ep.failed_candidates++ == 0) ep.first_failure = scores[i].message();
        }
      }
    } else {
      for (CandidateOutcome& c : s.candidates) {
        c.scored = true;
        switch (builtin) {
          case MpcBuiltin::kIdeal: c.score = -c.distance; break;
          case MpcBuiltin::kOracleLabel: c.score = c.label; break;
          case MpcBuiltin::kOracleDistance:
            c.score = std::clamp(1.0 - c.distance / std::max(ep.start_distance, 1e-6), 0.0, 1.0);
            break;
        }
      }
    }
    double lo = 0, hi = 0, sum = 0, sum2 = 0;
    int n = 0;
    std::vector<double> scored_scores, scored_labels;  // for the rank correlation
    for (size_t i = 0; i < s.candidates.size(); ++i) {
      const CandidateOutcome& c = s.candidates[i];
      if (!c.scored) continue;
      scored_scores.push_back(c.score);
      scored_labels.push_back(c.label);
      lo = n == 0 ? c.score : std::min(lo, c.score);
      hi = n == 0 ? c.score : std::max(hi, c.score);
      sum += c.score;
      sum2 += c.score * c.score;
      ++n;
      if (s.chosen < 0 || c.score > s.candidates[static_cast<size_t>(s.chosen)].score) s.chosen = static_cast<int>(i);
    }
    s.spread = hi - lo;
    s.score_sd = n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0;
    s.rank_correlation = spearman(scored_scores, scored_labels);
    if (groups && s.chosen >= 0) {
      CandidateGroup g;
      g.task = task;
      g.instruction = e.scene.instruction;
      g.seed = seed;
      g.step = step;
      g.chosen = s.chosen;
      g.frame_index = frame_index;
      g.episode_length = episode_length;
      for (size_t i = 0; i < candidates.size(); ++i) {
        const CandidateOutcome& c = s.candidates[i];
        g.labels.push_back(static_cast<float>(c.label));
        g.distances.push_back(static_cast<float>(c.distance));
        g.scores.push_back(static_cast<float>(c.scored ? c.score : std::nan("")));
        auto& frames = g.frames.emplace_back();
        for (int v = 0; v < e.views; ++v) {
          for (size_t index : picked) frames.push_back(frame_at(i, v, index));
          frames.push_back(rolled[i].images[static_cast<size_t>(v)].back());
        }
      }
      groups(std::move(g));
    }
    if (s.chosen < 0) {
      ep.stopped = "every candidate of step " + std::to_string(step) + " failed to score (first: " + ep.first_failure + ")";
      ep.steps.push_back(std::move(s));
      break;
    }
    // Execute the chosen candidate on the main lane, recording the timeline as it moves.
    const auto x0 = Clock::now();
    if (Status st = main.state()->restore(*saved); !st) throw RunError(st.message());
    MpcTimes t;
    Rollout done = rollout(lanes_[0], candidates[static_cast<size_t>(s.chosen)], {}, true, t);
    add_times(times_, t);
    for (size_t k = 0; k < done.recorded_times.size(); ++k) {
      e.times.push_back(done.recorded_times[k]);
      for (int v = 0; v < e.views; ++v)
        e.frames[static_cast<size_t>(v)].push_back(std::move(done.recorded[static_cast<size_t>(v)][k]));
    }
    e.q = done.outcome.commanded;
    e.opening = done.outcome.commanded_opening;
    e.tracker = done.tracker;
    e.releasing = done.releasing;
    s.distance = done.outcome.distance;
    s.label = done.outcome.label;
    ep.d_min = std::min(ep.d_min, done.outcome.distance);
    render(*video_, main, 0, ep.frames.emplace_back(), times_.render);
    times_.execute_wall += since(x0);
    ep.steps.push_back(std::move(s));
    ++times_.decisions;
  }
  return ep;
}

}  // namespace densereward
