#include "core/rl/rl_env_options.h"

#include "core/common/errors.h"

namespace densereward {

const OptionTable<RlEnvOptions>& rl_env_table() {
  using O = RlEnvOptions;
  static const OptionTable<O> table =
      OptionTable<O>("rl", "the reinforcement-learning environment (Python: densereward.Env)")
          .texts("tasks", &O::tasks, "target objects; reset(seed) picks one of them by the seed")
          .text("container", &O::container, "the container on the table")
          .choice("goal", &O::goal, {"lift", "place"},
                  "lift (the object held lift_height above its rest) or place (in the container, let go)")
          .number("lift_height", &O::lift_height, 0.005, 0.5, "goal lift: how high the held object must rise (m)")
          .number("control_hz", &O::control_hz, 1.0, 200.0, "environment steps per simulated second")
          .integer("max_steps", &O::max_steps, 1, 100000, "steps before an episode is truncated")
          .number("max_translation", &O::max_translation, 0.001, 0.2, "end-effector motion per axis for an action of 1 (m)")
          .flag("terminate_on_success", &O::terminate_on_success, "end the episode when the goal is reached")
          .choice("out_of_bounds", &O::out_of_bounds, {"clip", "error"},
                  "actions outside [-1, 1]: clip them (info action_clipped) or refuse them")
          .flag("privileged", &O::privileged, "put the object's pose in the observation")
          .texts("cameras", &O::cameras, "cameras whose images are in the observation")
          .integer("image_size", &O::image_size, 16, 1024, "side of the observation images (px)")
          .choice("reward", &O::reward, {"sparse", "dense", "ppo", "dsrl", "shaped"},
                  "sparse, dense (the scorer's score), ppo or dsrl (the paper's rules), shaped (potential-based, recommended)")
          .text("scorer", &O::scorer, "scorer plugin of the dense, ppo and dsrl rewards (its keys: --set scorer.KEY=...)")
          .integer("chunk", &O::chunk, 1, 100000, "ppo: steps per scored chunk (C)")
          .number("alpha", &O::alpha, 0.0, 1e6, "ppo: weight of the sparse reward")
          .number("beta", &O::beta, -1.0, 1e6, "ppo: weight of the score (-1: chunk / max_steps)")
          .number("shaping_lambda", &O::shaping_lambda, 0.0, 1.0, "shaped: weight of the shaping term")
          .number("gamma", &O::gamma, 0.0, 1.0, "shaped: the learner's discount (use the learner's own)")
          .integer("score_every", &O::score_every, 1, 100000,
                   "dense, dsrl, shaped: score every this many steps (and at the episode's last), the last score held between")
          .check([](const O& o) {
            if (o.tasks.empty()) throw ConfigError("rl.tasks: name at least one target object");
          });
  return table;
}

ParamList rl_env_params() { return rl_env_table().params(); }

RlReward rl_reward(const std::string& name) {
  if (name == "sparse") return RlReward::kSparse;
  if (name == "dense") return RlReward::kDense;
  if (name == "ppo") return RlReward::kPpo;
  if (name == "dsrl") return RlReward::kDsrl;
  if (name == "shaped") return RlReward::kShaped;
  throw ConfigError("rl.reward: '" + name + "' is none of sparse, dense, ppo, dsrl, shaped");
}

std::vector<std::string> rl_reward_warnings(const RlEnvOptions& o) {
  const RlReward r = rl_reward(o.reward);
  const bool pays_every_step = r == RlReward::kDense || (r == RlReward::kPpo && o.beta != 0.0);
  if (!pays_every_step || !o.terminate_on_success) return {};
  return {"rl.reward: " + o.reward + " pays a positive score on every " + (r == RlReward::kPpo ? "chunk" : "step") +
          ", and rl.terminate_on_success: true ends the episode at success: a policy that hovers short of the goal "
          "until rl.max_steps earns more than one that reaches it. Use rl.reward: shaped (potential-based, it keeps "
          "the task's optimum), or rl.terminate_on_success: false"};
}

RlEnvOptions rl_env_options(const Params& section) { return rl_env_table().read(section); }

}  // namespace densereward
