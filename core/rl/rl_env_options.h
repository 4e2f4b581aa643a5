// The `rl:` section: the reinforcement-learning environment (core/rl/rl_env.h; Python's
// densereward.Env). The struct's initialisers are the section's defaults; its table
// (core/common/option_table.h) declares the keys from them.
#pragma once

#include <string>
#include <vector>

#include "core/common/option_table.h"
#include "densereward/params.h"

namespace densereward {

// The reward an environment step returns (`rl.reward`):
//   sparse  1 on the step the task first succeeds, else 0
//   dense   the scorer's score of the step's frame, every step
//   ppo     the paper's PPO rule: alpha * sparse + beta * the scorer's score on the last step of
//           every chunk of `chunk` steps (and the episode's last), beta = chunk / max_steps unless set
//   dsrl    the paper's DSRL rule: -1 + score, the last step of a successful episode the score alone
//   shaped  potential-based: sparse + shaping_lambda * (gamma * score' - score), the score after a
//           success 0 (the recommended dense form: it keeps the task's optimum; reward_shaping.h)
// dense, dsrl and shaped score every `score_every` steps (and at the episode's last), holding the
// last score between; ppo scores at the end of every chunk of `chunk` steps.
enum class RlReward { kSparse, kDense, kPpo, kDsrl, kShaped };

struct RlEnvOptions {
  std::vector<std::string> tasks{"can", "cup", "lemon"};  // target objects; reset(seed) picks one by the seed
  std::string container = "plate";
  std::string goal = "lift";           // "lift": the object held lift_height above its rest; "place": in the container, let go
  double lift_height = 0.05;           // m (goal lift)
  double control_hz = 20.0;            // environment steps per simulated second
  int max_steps = 100;                 // steps before the episode is truncated
  double max_translation = 0.02;       // m of end-effector motion per axis for an action of 1
  bool terminate_on_success = true;
  std::string out_of_bounds = "clip";  // "clip" actions outside [-1, 1] (info action_clipped) or "error"
  bool privileged = true;              // the object's pose in the observation
  std::vector<std::string> cameras{};  // cameras whose images are in the observation
  int image_size = 64;                 // their side (px)
  std::string reward = "sparse";       // sparse | dense | ppo | dsrl (RlReward)
  std::string scorer = "oracle";       // the scorer plugin of dense, ppo and dsrl (its keys: scorer.KEY)
  int chunk = 5;                       // ppo: C
  double alpha = 1.0;                  // ppo: weight of the sparse reward
  double beta = -1.0;                  // ppo: weight of the score (-1: chunk / max_steps)
  double shaping_lambda = 1.0;         // shaped: weight of the shaping term, [0, 1]
  double gamma = 0.99;                 // shaped: the learner's discount, [0, 1]
  int score_every = 1;                 // dense, dsrl, shaped: steps between scorings
};

// The section's table: its keys (types, defaults from RlEnvOptions{}, ranges, docs), reader and JSON.
const OptionTable<RlEnvOptions>& rl_env_table();
ParamList rl_env_params();
// Reads a checked `rl:` section (goal, reward and out_of_bounds are declared choices, refused by
// the config loader); ConfigError for an empty task list.
RlEnvOptions rl_env_options(const Params& section);
RlReward rl_reward(const std::string& name);
// What a reader of the section should know before training on it: a reward positive on every
// step (dense) or every chunk (ppo) with rl.terminate_on_success pays lingering short of the goal
// more than reaching it. Each warning names the keys.
std::vector<std::string> rl_reward_warnings(const RlEnvOptions& options);

}  // namespace densereward
