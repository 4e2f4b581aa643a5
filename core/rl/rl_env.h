// RlEnv: a reinforcement-learning environment over any physics backend plugin, the C++ side of
// Python's `densereward.Env` (a gymnasium.Env; core/python/).
//
// reset(seed) starts the arm session (core/episode/arm_session.h) in the scene of that seed (the
// task picked from rl.tasks by a hash of the seed): built, settled, its EpisodeTracker, the one that
// labels the datasets, started. step(action) takes the MPC action space: an end-effector translation
// (3 values in [-1, 1], times rl.max_translation metres, orientation held) and a gripper command
// (> 0 closes, <= 0 opens; robosuite's sign), which the session executes as it executes MPC's
// candidates, for 1 / rl.control_hz seconds, feeding the tracker every control step; it returns the
// observation, the reward of rl.reward, and what the tracker saw.
// A scorer that needs images gets its cameras' frames at its input size with its history picked
// by time from the episode's frames (densereward/history.h), as in evaluation and MPC.
//
// Errors: a non-finite action, or one outside [-1, 1] with rl.out_of_bounds = error, throws
// std::invalid_argument (the episode goes on); step() after the episode ended, or a scorer that
// fails, throws RunError and the episode is over until the next reset(). An engine that gives up
// mid-step (an unstable state) does not throw: the step is truncated with reward 0, the last good
// observation and RlStep::physics_fault, so that a training run goes on with the next reset.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/episode/arm_session.h"
#include "core/episode/episode_options.h"
#include "core/rl/reward_shaping.h"
#include "core/rl/rl_env_options.h"
#include "core/scene/world_factory.h"
#include "densereward/physics_backend.h"
#include "densereward/renderer.h"
#include "densereward/scorer.h"

namespace densereward {

struct RlObservation {
  VecX joint_positions, joint_velocities;  // the arm's
  double gripper_opening = 0;              // m between the fingers
  Vec3 ee_position = Vec3::Zero();
  Quat ee_orientation = Quat::Identity();
  Vec3 object_position = Vec3::Zero();     // rl.privileged
  Quat object_orientation = Quat::Identity();
  std::vector<Image> images;               // rl.cameras, in order
};

struct RlEvent {
  std::string type, detail;
};

struct RlStep {
  RlObservation observation;
  double reward = 0;
  bool terminated = false, truncated = false;
  // What the tracker saw.
  std::string phase;
  double progress = 0;                     // the dataset's label of the state (oracle progress)
  std::vector<RlEvent> events;             // raised during this step, in order
  bool success = false;                    // the goal holds now
  bool collision = false, dropped = false; // in a collision stretch now; the object was dropped this episode
  bool holding = false;                    // the tracker's verdict: the object gripped, off the table, moving with the hand
  Vec3 container_position = Vec3::Zero();  // rl.privileged: the container's centre
  bool action_clipped = false;
  std::optional<double> score;             // the scorer's score, when this step asked it
  std::string physics_fault;               // the engine's reason when it gave up (the step is truncated, reward 0)
  int step = 0;                            // steps taken in the episode
};

class RlEnv {
 public:
  // `renderer` may be null when neither rl.cameras nor the scorer needs images; `scorer` may be
  // null for the sparse reward. Throws ConfigError for a missing camera or part.
  RlEnv(const WorldFactory& factory, const RlEnvOptions& options, const EpisodeOptions& episode,
        PhysicsBackend* physics, Renderer* renderer, Scorer* scorer, std::string scorer_name);
  ~RlEnv();

  // The observation of the settled scene, and its tracker state.
  RlStep reset(std::uint64_t seed);
  RlStep step(const std::vector<double>& action);

  [[nodiscard]] const RlEnvOptions& options() const { return o_; }
  [[nodiscard]] int arm_dof() const;
  [[nodiscard]] const std::string& task() const { return task_; }
  [[nodiscard]] const std::string& instruction() const { return session_.scene().instruction; }
  [[nodiscard]] bool ended() const { return ended_; }
  // Observation cameras' names, in order.
  [[nodiscard]] const std::vector<std::string>& cameras() const { return o_.cameras; }

 private:
  // The step after the action's checks: IK, the control steps, the frame, the reward.
  void advance(const std::vector<double>& action, RlStep& out);
  RlObservation observe();
  // What the tracker sees now: phase, progress, collision, drop, holding, the container.
  void describe_state(RlStep& out) const;
  void render_frame();
  [[nodiscard]] bool goal_reached() const;
  double score_now();
  // Whether step t (from 0) scores: every rl.score_every steps, and the episode's last.
  [[nodiscard]] bool scores_at(int t, bool last) const;

  const WorldFactory& factory_;
  RlEnvOptions o_;
  EpisodeOptions episode_;
  Renderer* renderer_;
  Scorer* scorer_;
  std::string scorer_name_;
  RlReward reward_;
  PpoShaping ppo_;
  PotentialShaping potential_;
  std::vector<CameraSpec> cams_;  // the observation cameras, then the scorer's others
  std::vector<std::string> cam_sources_;  // the config camera each of cams_ is (placed as each episode draws it)
  std::vector<int> scorer_cams_;  // the scorer's cameras, in its order: indices into cams_
  int scorer_views_ = 0;
  int control_steps_ = 5;         // control steps per environment step

  // The episode.
  std::string task_;
  ArmSession session_;
  int steps_ = 0;
  bool ended_ = true, succeeded_ = false, dropped_ = false;
  double phi_ = 0;                           // the last score (dense, dsrl, shaped hold it between scorings)
  std::vector<double> times_;                // the scorer's timeline
  std::vector<std::vector<Image>> frames_;   // [scorer view][frame]
  RlObservation last_observation_;
  std::vector<Image> rendered_;              // every camera's latest frame (cams_ order)
};

}  // namespace densereward
