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

PhysicsBackend* checked(PhysicsBackend* physics) {
  if (physics == nullptr) throw ConfigError("rl: no physics backend");
  return physics;
}

}  // namespace

RlEnv::RlEnv(const WorldFactory& factory, const RlEnvOptions& options, const EpisodeOptions& episode,
             PhysicsBackend* physics, Renderer* renderer, Scorer* scorer, std::string scorer_name)
    : factory_(factory),
      o_(options),
      episode_(episode),
      renderer_(renderer),
      scorer_(scorer),
      scorer_name_(std::move(scorer_name)),
      reward_(rl_reward(options.reward)),
      session_(factory, episode_, *checked(physics)) {
  if (reward_ != RlReward::kSparse && scorer_ == nullptr)
    throw ConfigError("rl.reward " + o_.reward + " needs a scorer (rl.scorer)");
  // The task objects and the container are the library's: checked here, not at the first reset().
  for (const std::string& n : o_.tasks) (void)factory_.library().object(n, "rl.tasks");
  (void)factory_.library().container(o_.container, "rl.container");
  ppo_.chunk = o_.chunk;
  ppo_.max_steps = o_.max_steps;
  ppo_.alpha = o_.alpha;
  ppo_.beta = o_.beta;
  potential_.lambda = o_.shaping_lambda;
  potential_.gamma = o_.gamma;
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
  const ArmReading& r = session_.reading();
  rendered_.resize(cams_.size());
  for (size_t c = 0; c < cams_.size(); ++c)
    if (Status s = renderer_->render(r.links, r.bodies, static_cast<int>(c), rendered_[c], nullptr); !s)
      throw RunError(s.message());
  for (int v = 0; v < scorer_views_; ++v)
    frames_[static_cast<size_t>(v)].push_back(rendered_[static_cast<size_t>(scorer_cams_[static_cast<size_t>(v)])]);
  if (scorer_views_ > 0) times_.push_back(session_.time());
}

RlObservation RlEnv::observe() {
  const ArmReading& r = session_.reading();
  RlObservation ob;
  ob.joint_positions = r.robot.arm_positions;
  ob.joint_velocities = r.robot.arm_velocities;
  ob.gripper_opening = r.robot.gripper_opening;
  ob.ee_position = r.ee.translation();
  ob.ee_orientation = Quat(r.ee.rotation());
  if (o_.privileged) {
    ob.object_position = r.object.translation();
    ob.object_orientation = Quat(r.object.rotation());
  }
  ob.images.assign(rendered_.begin(), rendered_.begin() + static_cast<std::ptrdiff_t>(std::min(rendered_.size(), o_.cameras.size())));
  return ob;
}

bool RlEnv::goal_reached() const {
  const StateSample s = session_.sample();
  const EpisodeTracker& t = session_.tracker();
  if (o_.goal == "place") return t.released() && t.in_container(s);
  return t.holding() && s.object_position.z() - session_.rest_pose().translation().z() >= o_.lift_height;
}

double RlEnv::score_now() {
  const StateSample last = session_.sample();
  const EpisodeTracker& t = session_.tracker();
  PrivilegedFrame privileged;
  privileged.progress = t.progress();
  privileged.reward_label = std::clamp(t.progress(), 0.0, 1.0);
  privileged.ee_object_distance = (last.ee_position - last.object_position).norm();
  privileged.object_container_distance = (last.object_position - last.container_position).norm();
  privileged.object_in_gripper = t.holding();
  ScoreInput in;
  in.instruction = session_.scene().instruction;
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

bool RlEnv::scores_at(int t, bool last) const { return ends_chunk(t, o_.score_every, last); }

RlStep RlEnv::reset(std::uint64_t seed) {
  ended_ = true;  // until the scene is built
  task_ = o_.tasks[static_cast<size_t>(derive_seed(kRlTaskDomain, seed, 0, 0) % o_.tasks.size())];
  session_.start(seed, task_, o_.container, "rl: the scene of task '" + task_ + "'");
  for (size_t k = 0; k < cams_.size(); ++k) cams_[k] = as_drawn(cams_[k], cam_sources_[k], session_.scene());
  if (!cams_.empty())
    if (Status s = renderer_->build(session_.world(), cams_); !s) throw RunError(s.message());
  steps_ = 0;
  succeeded_ = dropped_ = false;
  times_.clear();
  frames_.assign(static_cast<size_t>(scorer_views_), {});
  render_frame();
  // Phi(s_0): shaped needs it; dense and dsrl hold it until their first scoring.
  phi_ = 0;
  RlStep out;
  if (reward_ == RlReward::kShaped || (reward_ != RlReward::kSparse && reward_ != RlReward::kPpo && o_.score_every > 1))
    out.score = phi_ = score_now();
  ended_ = false;
  out.observation = last_observation_ = observe();
  describe_state(out);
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
  const double dt = control_steps_ * factory_.timestep() * factory_.steps_per_control();
  const ArmMotion m = session_.motion(o_.max_translation * Vec3(a[0], a[1], a[2]), a[3] > 0, dt);
  auto sink = [&](const char* type, const std::string& detail) {
    out.events.push_back({type, detail});
    if (std::string(type) == "drop") dropped_ = true;
  };
  try {
    session_.run(m, sink);
  } catch (const AttemptRejected& fault) {
    // The engine gave up (an unstable state): the episode ends here, truncated, with the last
    // good observation and no reward; info says why. Training goes on with the next reset.
    out.physics_fault = fault.what();
    out.truncated = true;
    out.observation = last_observation_;
    describe_state(out);
    out.step = ++steps_;
    ended_ = true;
    return;
  }
  ++steps_;
  render_frame();

  const bool success = goal_reached();
  const bool first_success = success && !succeeded_;
  succeeded_ = succeeded_ || success;
  out.terminated = success && o_.terminate_on_success;
  out.truncated = !out.terminated && steps_ >= o_.max_steps;
  const bool last = out.terminated || out.truncated;
  const double sparse = first_success ? 1.0 : 0.0;
  const double phi = phi_;
  if (reward_ == RlReward::kPpo ? ends_chunk(steps_ - 1, ppo_.chunk, last)
                                : reward_ != RlReward::kSparse && scores_at(steps_ - 1, last)) {
    out.score = score_now();
    phi_ = *out.score;
  }
  switch (reward_) {
    case RlReward::kSparse: out.reward = sparse; break;
    case RlReward::kDense: out.reward = phi_; break;
    case RlReward::kPpo: out.reward = ppo_step_reward(sparse, out.score, ppo_); break;
    case RlReward::kDsrl: out.reward = dsrl_step_reward(phi_, last && succeeded_); break;
    case RlReward::kShaped: out.reward = potential_step_reward(sparse, phi, phi_, out.terminated, potential_); break;
  }
  ended_ = last;
  out.observation = last_observation_ = observe();
  describe_state(out);
  out.success = success;
  out.step = steps_;
}

void RlEnv::describe_state(RlStep& out) const {
  const EpisodeTracker& t = session_.tracker();
  out.phase = phase_name(t.phase());
  out.progress = std::clamp(t.progress(), 0.0, 1.0);
  out.collision = t.in_collision();
  out.dropped = dropped_;
  out.holding = t.holding();
  if (o_.privileged) out.container_position = session_.sample().container_position;
}

}  // namespace densereward
