#include "core/mpc/mpc_runner.h"

#include <chrono>
#include <cmath>

#include "core/common/errors.h"

namespace densereward {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int index_of(const WorldSpec& w, const std::string& name) {
  for (size_t i = 0; i < w.bodies.size(); ++i)
    if (w.bodies[i].name == name) return static_cast<int>(i);
  return -1;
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

MpcRunner::MpcRunner(const WorldFactory& factory, const MpcOptions& options, PhysicsBackend& physics,
                     Renderer& renderer, const std::string& physics_name)
    : factory_(factory), o_(options), physics_(physics), renderer_(renderer) {
  if (physics.state() == nullptr)
    throw ConfigError("mpc needs a physics backend that can save and restore its full state; '" + physics_name +
                      "' cannot (PhysicsBackend::state() is null)");
}

CandidateOutcome MpcRunner::execute(const Candidate& c, const WorldSpec& world, int object) {
  const RobotKinematics& kin = factory_.kinematics();
  CandidateOutcome out;
  VecX goal = q_;
  double opening = opening_;
  if (c.toggle) {
    opening = opening_ > kin.max_opening() / 2 ? 0.0 : kin.max_opening();
  } else {
    auto t0 = Clock::now();
    Pose target = kin.ee_pose(q_);
    target.translation() += c.delta;
    const auto ik = kin.solve_ik(target, q_);
    times_.ik += since(t0);
    if (ik.ok) goal = ik.q;  // an unreachable target leaves the arm where it is
  }
  const auto t0 = Clock::now();
  const int steps = std::max(1, static_cast<int>(std::lround(o_.action_time / (factory_.timestep() * factory_.steps_per_control()))));
  const VecX start = q_;
  for (int k = 1; k <= steps; ++k) {
    const double f = static_cast<double>(k) / steps;
    physics_.set_joint_targets(start + f * (goal - start), (goal - start) / o_.action_time);
    physics_.set_gripper(opening, 10.0);
    if (Status s = physics_.step(factory_.steps_per_control()); !s) throw RunError(s.message());
  }
  physics_.set_joint_targets(goal, VecX::Zero(goal.size()));
  times_.physics += since(t0);
  const RobotState rs = physics_.robot_state();
  out.commanded = goal;
  out.commanded_opening = opening;
  out.arm = rs.arm_positions;
  out.opening = rs.gripper_opening;
  const Pose obj = *physics_.body_pose(world.bodies[static_cast<size_t>(object)].name);
  out.distance = (kin.ee_pose(rs.arm_positions).translation() - obj.translation()).norm();
  return out;
}

MpcEpisode MpcRunner::run(const std::string& task, std::uint64_t seed, Scorer* scorer) {
  MpcEpisode ep;
  ep.task = task;
  ep.seed = seed;
  SceneInstance scene;
  const WorldSpec world = factory_.make_for(seed, task, o_.container, scene);
  if (Status s = physics_.build(world); !s) throw RunError(s.message());
  std::vector<CameraSpec> cams;
  for (const CameraSpec& c : factory_.cameras())
    if (c.name == o_.camera) cams.push_back(c);
  if (cams.empty()) throw ConfigError("mpc.camera: no camera named '" + o_.camera + "' in 'cameras'");
  if (Status s = renderer_.build(world, cams); !s) throw RunError(s.message());
  const int object = index_of(world, scene.target);
  const RobotKinematics& kin = factory_.kinematics();
  q_ = world.robot.home;
  opening_ = kin.max_opening();
  physics_.set_joint_targets(q_, VecX::Zero(q_.size()));
  if (Status s = physics_.step(static_cast<int>(0.3 / factory_.timestep())); !s) throw RunError(s.message());

  std::vector<Pose> links, bodies;
  auto render = [&](Image& out) {
    const auto t0 = Clock::now();
    physics_.poses(links, bodies);
    if (Status s = renderer_.render(links, bodies, 0, out, nullptr); !s) throw RunError(s.message());
    times_.render += since(t0);
  };
  Image first;
  render(first);
  ep.frames.push_back(first);
  const Pose obj0 = *physics_.body_pose(scene.target);
  ep.start_distance = (kin.ee_pose(physics_.robot_state().arm_positions).translation() - obj0.translation()).norm();
  ep.d_min = ep.start_distance;
  const std::vector<Candidate> candidates = mpc_candidates(o_.d);
  const int H = scorer ? std::max(0, scorer->history_length()) : 0;
  const int stride = scorer ? std::max(1, scorer->frame_stride()) : 1;

  for (int step = 0; step < o_.steps; ++step) {
    const auto saved = physics_.state()->save();
    const VecX q_before = q_;
    const double opening_before = opening_;
    MpcStep s;
    std::vector<Image> images(candidates.size());
    for (size_t i = 0; i < candidates.size(); ++i) {
      auto t0 = Clock::now();
      if (Status st = physics_.state()->restore(*saved); !st) throw RunError(st.message());
      q_ = q_before;
      opening_ = opening_before;
      times_.restore += since(t0);
      s.candidates.push_back(execute(candidates[i], world, object));
      if (scorer) render(images[i]);
    }
    // Score all candidates in one batch, with the executed history.
    if (scorer) {
      std::vector<PrivilegedFrame> privileged(candidates.size());
      std::vector<ScoreInput> inputs(candidates.size());
      for (size_t i = 0; i < candidates.size(); ++i) {
        const double dist = s.candidates[i].distance;
        privileged[i].ee_object_distance = dist;
        privileged[i].progress = std::clamp(1.0 - dist / std::max(ep.start_distance, 1e-6), 0.0, 1.0);
        privileged[i].reward_label = privileged[i].progress;  // the oracle follows measured progress
        ScoreInput& in = inputs[i];
        in.instruction = scene.instruction;
        const int now = static_cast<int>(ep.frames.size());  // index of this candidate's frame
        for (int k = H; k >= 1; --k)
          in.history.push_back(ep.frames[static_cast<size_t>(std::max(0, now - k * stride))].view());
        in.current = images[i].view();
        in.frame_index = now;
        in.privileged = &privileged[i];
      }
      const auto t0 = Clock::now();
      const std::vector<Result<double>> scores = scorer->score_batch(inputs);
      times_.scorer += since(t0);
      for (size_t i = 0; i < scores.size(); ++i) {
        s.candidates[i].scored = scores[i].is_ok();
        if (scores[i]) s.candidates[i].score = *scores[i];
        else ++ep.failed_candidates;
      }
    } else {  // ideal: the true distance
      for (CandidateOutcome& c : s.candidates) {
        c.score = -c.distance;
        c.scored = true;
      }
    }
    for (size_t i = 0; i < s.candidates.size(); ++i)
      if (s.candidates[i].scored && (s.chosen < 0 || s.candidates[i].score > s.candidates[static_cast<size_t>(s.chosen)].score))
        s.chosen = static_cast<int>(i);
    if (Status st = physics_.state()->restore(*saved); !st) throw RunError(st.message());
    q_ = q_before;
    opening_ = opening_before;
    if (s.chosen < 0) {
      ep.stopped = "every candidate of step " + std::to_string(step) + " failed to score";
      ep.steps.push_back(std::move(s));
      break;
    }
    const CandidateOutcome done = execute(candidates[static_cast<size_t>(s.chosen)], world, object);
    q_ = done.commanded;
    opening_ = done.commanded_opening;
    s.distance = done.distance;
    ep.d_min = std::min(ep.d_min, done.distance);
    Image frame;
    render(frame);
    ep.frames.push_back(frame);
    ep.steps.push_back(std::move(s));
    ++times_.decisions;
  }
  return ep;
}

}  // namespace densereward
