#include "core/rl/rl_env.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/common/errors.h"
#include "core/common/seed_hash.h"
#include "core/scene/appearance.h"
#include "densereward/history.h"

namespace densereward {
namespace {

constexpr std::uint64_t kRlTaskDomain = 0x726c7461736bULL;  // "rltask"

}  // namespace

RlEnv::RlEnv(const WorldFactory& factory, const RlEnvOptions& options, const EpisodeOptions& episode,
             PhysicsBackend* physics, Renderer* renderer, Scorer* scorer, std::string scorer_name)
    : factory_(factory),
      o_(options),
      episode_(episode),
      physics_(physics),
      renderer_(renderer),
      scorer_(scorer),
      scorer_name_(std::move(scorer_name)),
      reward_(rl_reward(options.reward)) {
  if (physics_ == nullptr) throw ConfigError("rl: no physics backend");
  if (reward_ != RlReward::kSparse && scorer_ == nullptr)
    throw ConfigError("rl.reward " + o_.reward + " needs a scorer (rl.scorer)");
  ppo_.chunk = o_.chunk;
  ppo_.max_steps = o_.max_steps;
  ppo_.alpha = o_.alpha;
  ppo_.beta = o_.beta;
  auto camera = [&](const std::string& name, const std::string& why) {
    for (const CameraSpec& c : factory_.cameras())
      if (c.name == name) return c;
    throw ConfigError("rl: no camera named '" + name + "' in 'cameras' (" + why + ")");
  };
  for (const std::string& n : o_.cameras) {
    CameraSpec c = camera(n, "rl.cameras");
    c.width = c.height = o_.image_size;
    cams_.push_back(c);
    cam_sources_.push_back(n);
  }
  if (scorer_ != nullptr && reward_ != RlReward::kSparse && scorer_->needs_images()) {
    std::vector<std::string> names = scorer_->cameras();
    // A scorer that names no camera sees the first observation camera, else the config's first.
    if (names.empty() && !o_.cameras.empty()) names.push_back(o_.cameras.front());
    if (names.empty() && !factory_.cameras().empty()) names.push_back(factory_.cameras().front().name);
    if (names.empty()) throw ConfigError("rl: the scorer '" + scorer_name_ + "' sees images, and the config has no camera");
    const int size = scorer_->preferred_image_size();
    for (const std::string& n : names) {
      CameraSpec c = camera(n, "the scorer '" + scorer_name_ + "' sees it");
      if (size > 0) c.width = c.height = size;
      // An observation camera of the same name and size is rendered once for both.
      int index = -1;
      for (size_t k = 0; k < o_.cameras.size(); ++k)
        if (o_.cameras[k] == n && cams_[k].width == c.width && cams_[k].height == c.height) index = static_cast<int>(k);
      if (index < 0) {
        c.name = "__scorer_" + c.name;  // the renderer's camera names must differ
        index = static_cast<int>(cams_.size());
        cams_.push_back(c);
        cam_sources_.push_back(n);
      }
      scorer_cams_.push_back(index);
    }
    scorer_views_ = static_cast<int>(scorer_cams_.size());
  }
  if (!cams_.empty() && renderer_ == nullptr)
    throw ConfigError("rl: cameras are rendered, but the config has no 'renderer'");
  const double control_dt = factory_.timestep() * factory_.steps_per_control();
  control_steps_ = std::max(1, static_cast<int>(std::lround(1.0 / (o_.control_hz * control_dt))));
}

RlEnv::~RlEnv() = default;

int RlEnv::arm_dof() const { return static_cast<int>(factory_.robot().home.size()); }

void RlEnv::render_frame() {
  if (cams_.empty()) return;
  physics_->poses(links_, bodies_poses_);
  rendered_.resize(cams_.size());
  for (size_t c = 0; c < cams_.size(); ++c)
    if (Status s = renderer_->render(links_, bodies_poses_, static_cast<int>(c), rendered_[c], nullptr); !s)
      throw RunError(s.message());
  for (int v = 0; v < scorer_views_; ++v)
    frames_[static_cast<size_t>(v)].push_back(rendered_[static_cast<size_t>(scorer_cams_[static_cast<size_t>(v)])]);
  if (scorer_views_ > 0) times_.push_back(physics_->time());
}

RlObservation RlEnv::observe() {
  RlObservation ob;
  const RobotState rs = physics_->robot_state();
  ob.joint_positions = rs.arm_positions;
  ob.joint_velocities = rs.arm_velocities;
  ob.gripper_opening = rs.gripper_opening;
  const Pose ee = factory_.kinematics().ee_pose(rs.arm_positions);
  ob.ee_position = ee.translation();
  ob.ee_orientation = Quat(ee.rotation());
  if (o_.privileged) {
    const Pose obj = *physics_->body_pose(bodies_.object);
    ob.object_position = obj.translation();
    ob.object_orientation = Quat(obj.rotation());
  }
  ob.images.assign(rendered_.begin(), rendered_.begin() + static_cast<std::ptrdiff_t>(std::min(rendered_.size(), o_.cameras.size())));
  return ob;
}

bool RlEnv::goal_reached(const StateSample& s) const {
  if (o_.goal == "place") return tracker_->released() && tracker_->in_container(s);
  return s.finger_contacts > 0 && tracker_->object_held(s) && s.object_position.z() - rest_z_ >= o_.lift_height;
}

double RlEnv::score_now() {
  PrivilegedFrame privileged;
  privileged.progress = tracker_->progress();
  privileged.reward_label = std::clamp(tracker_->progress(), 0.0, 1.0);
  privileged.ee_object_distance = (last_.ee_position - last_.object_position).norm();
  privileged.object_container_distance = (last_.object_position - last_.container_position).norm();
  privileged.object_in_gripper = last_.finger_contacts > 0 && tracker_->object_held(last_);
  ScoreInput in;
  in.instruction = scene_.instruction;
  in.frame_index = steps_;
  in.episode_length = o_.max_steps + 1;
  in.privileged = &privileged;
  if (scorer_views_ > 0) {
    const std::vector<size_t> picked =
        history_frames(times_, times_.size() - 1, std::max(0, scorer_->history_length()), scorer_->history_stride());
    for (int v = 0; v < scorer_views_; ++v) {
      const std::vector<Image>& f = frames_[static_cast<size_t>(v)];
      std::vector<ImageView> history;
      for (size_t i : picked) history.push_back(f[i].view());
      if (v == 0) {
        in.history = history;
        in.current = f.back().view();
      } else {
        in.more.push_back({history, f.back().view()});
      }
    }
  }
  const Result<double> r = scorer_->score(in);
  if (!r) {
    throw RunError("scorer '" + scorer_name_ + "' failed at step " + std::to_string(steps_) + ": " + r.message() +
                   " (the episode is over; call reset())");
  }
  return *r;
}

RlStep RlEnv::reset(std::uint64_t seed) {
  ended_ = true;  // until the scene is built
  task_ = o_.tasks[static_cast<size_t>(derive_seed(kRlTaskDomain, seed, 0, 0) % o_.tasks.size())];
  world_ = factory_.make_for(seed, task_, o_.container, scene_);
  const TrackedParts parts = tracked_parts(world_, scene_, "rl: the scene of task '" + task_ + "'");
  bodies_ = parts.bodies;
  probe_.emplace(world_, parts.object, parts.table, episode_.impact_force);
  if (Status s = physics_->build(world_); !s) throw RunError(s.message());
  for (size_t k = 0; k < cams_.size(); ++k) cams_[k] = as_drawn(cams_[k], cam_sources_[k], scene_);
  if (!cams_.empty())
    if (Status s = renderer_->build(world_, cams_); !s) throw RunError(s.message());
  const RobotKinematics& kin = factory_.kinematics();
  q_ = world_.robot.home;
  opening_ = kin.max_opening();
  releasing_ = false;
  physics_->set_joint_targets(q_, VecX::Zero(q_.size()));
  physics_->set_gripper(opening_, episode_.grip_force);
  if (Status s = physics_->step(static_cast<int>(std::lround(episode_.settle_time / factory_.timestep()))); !s)
    throw RunError(s.message());
  probe_->set_baseline(physics_->contacts());
  const Vec3 obj0 = physics_->body_pose(scene_.target)->translation();
  rest_z_ = obj0.z();
  TrackerThresholds thresholds;
  thresholds.d_place = episode_.d_place;
  thresholds.lift_height = episode_.lift_height;
  TrackerStart start;
  start.object_position = obj0;
  start.ee_object_distance = (kin.ee_pose(physics_->robot_state().arm_positions).translation() - obj0).norm();
  start.object_half_height = scene_.object_half_height;
  tracker_.emplace(thresholds, ProgressWeights{}, start);
  last_ = sample_state(*physics_, kin, bodies_, *probe_, false, false);
  steps_ = 0;
  succeeded_ = dropped_ = false;
  times_.clear();
  frames_.assign(static_cast<size_t>(scorer_views_), {});
  render_frame();
  ended_ = false;
  RlStep out;
  out.observation = last_observation_ = observe();
  out.phase = phase_name(tracker_->phase());
  out.progress = std::clamp(tracker_->progress(), 0.0, 1.0);
  return out;
}

RlStep RlEnv::step(const std::vector<double>& action) {
  if (ended_) throw RunError("step() after the episode ended (or before any reset()): call reset() first");
  if (action.size() != 4)
    throw std::invalid_argument("an action has 4 values (dx, dy, dz, gripper), got " + std::to_string(action.size()));
  RlStep out;
  std::vector<double> a = action;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i])) throw std::invalid_argument("action[" + std::to_string(i) + "] is not finite");
    if (a[i] < -1.0 || a[i] > 1.0) {
      if (o_.out_of_bounds == "error")
        throw std::invalid_argument("action[" + std::to_string(i) + "] = " + std::to_string(a[i]) +
                                    " is outside [-1, 1] (rl.out_of_bounds: error)");
      a[i] = std::clamp(a[i], -1.0, 1.0);
      out.action_clipped = true;
    }
  }
  // Past this point the simulation has moved: whatever fails ends the episode.
  try {
    advance(a, out);
  } catch (...) {
    ended_ = true;
    throw;
  }
  return out;
}

void RlEnv::advance(const std::vector<double>& a, RlStep& out) {
  const RobotKinematics& kin = factory_.kinematics();
  // The translation from the commanded pose (measured poses would let the arm's sag accumulate).
  Pose target = kin.ee_pose(q_);
  target.translation() += o_.max_translation * Vec3(a[0], a[1], a[2]);
  VecX goal = q_;
  if (const auto ik = kin.solve_ik(target, q_); ik.ok) goal = ik.q;  // an unreachable target leaves the arm still
  const bool close = a[3] > 0;
  const double opening = close ? 0.0 : kin.max_opening();
  if (!close && opening_ < kin.max_opening() / 2 && tracker_->phase() >= Phase::kLift) releasing_ = true;
  const VecX from = q_;
  const double dt = control_steps_ * factory_.timestep() * factory_.steps_per_control();
  auto sink = [&](const char* type, const std::string& detail) {
    out.events.push_back({type, detail});
    if (std::string(type) == "drop") dropped_ = true;
  };
  for (int k = 1; k <= control_steps_; ++k) {
    const double f = static_cast<double>(k) / control_steps_;
    physics_->set_joint_targets(from + f * (goal - from), (goal - from) / dt);
    physics_->set_gripper(opening, episode_.grip_force);
    if (Status s = physics_->step(factory_.steps_per_control()); !s) {
      // The engine gave up (an unstable state): the episode ends here, truncated, with the last
      // good observation and no reward; info says why. Training goes on with the next reset.
      out.physics_fault = s.message();
      out.truncated = true;
      out.observation = last_observation_;
      out.phase = phase_name(tracker_->phase());
      out.progress = std::clamp(tracker_->progress(), 0.0, 1.0);
      out.dropped = dropped_;
      out.step = ++steps_;
      ended_ = true;
      return;
    }
    last_ = sample_state(*physics_, kin, bodies_, *probe_, tracker_->in_collision(), releasing_);
    tracker_->update(last_, sink);
  }
  physics_->set_joint_targets(goal, VecX::Zero(goal.size()));
  q_ = goal;
  opening_ = opening;
  ++steps_;
  render_frame();

  const bool success = goal_reached(last_);
  const bool first_success = success && !succeeded_;
  succeeded_ = succeeded_ || success;
  out.terminated = success && o_.terminate_on_success;
  out.truncated = !out.terminated && steps_ >= o_.max_steps;
  const bool last = out.terminated || out.truncated;
  const double sparse = first_success ? 1.0 : 0.0;
  switch (reward_) {
    case RlReward::kSparse: out.reward = sparse; break;
    case RlReward::kDense: out.score = score_now(); out.reward = *out.score; break;
    case RlReward::kPpo:
      if (ends_chunk(steps_ - 1, ppo_.chunk, last)) out.score = score_now();
      out.reward = ppo_step_reward(sparse, out.score, ppo_);
      break;
    case RlReward::kDsrl:
      out.score = score_now();
      out.reward = dsrl_step_reward(*out.score, last && succeeded_);
      break;
  }
  ended_ = last;
  out.observation = last_observation_ = observe();
  out.phase = phase_name(tracker_->phase());
  out.progress = std::clamp(tracker_->progress(), 0.0, 1.0);
  out.success = success;
  out.collision = tracker_->in_collision();
  out.dropped = dropped_;
  out.step = steps_;
}

}  // namespace densereward
