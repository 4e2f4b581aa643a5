#include "core/rl/rl_env_options.h"

#include "core/common/errors.h"

namespace densereward {

ParamList rl_env_params() {
  const RlEnvOptions d;
  return {param_strings("tasks", d.tasks, "target objects; reset(seed) picks one of them by the seed"),
          param_string("container", d.container, "the container on the table"),
          param_choice("goal", d.goal, {"lift", "place"}, "lift (the object held lift_height above its rest) or place (in the container, let go)"),
          param_double("lift_height", d.lift_height, 0.005, 0.5, "goal lift: how high the held object must rise (m)"),
          param_double("control_hz", d.control_hz, 1.0, 200.0, "environment steps per simulated second"),
          param_int("max_steps", d.max_steps, 1, 100000, "steps before an episode is truncated"),
          param_double("max_translation", d.max_translation, 0.001, 0.2, "end-effector motion per axis for an action of 1 (m)"),
          param_bool("terminate_on_success", d.terminate_on_success, "end the episode when the goal is reached"),
          param_choice("out_of_bounds", d.out_of_bounds, {"clip", "error"}, "actions outside [-1, 1]: clip them (info action_clipped) or refuse them"),
          param_bool("privileged", d.privileged, "put the object's pose in the observation"),
          param_strings("cameras", d.cameras, "cameras whose images are in the observation"),
          param_int("image_size", d.image_size, 16, 1024, "side of the observation images (px)"),
          param_choice("reward", d.reward, {"sparse", "dense", "ppo", "dsrl"}, "sparse, dense (the scorer's score), ppo or dsrl (the paper's rules)"),
          param_string("scorer", d.scorer, "scorer plugin of the dense, ppo and dsrl rewards (its keys: --set scorer.KEY=...)"),
          param_int("chunk", d.chunk, 1, 100000, "ppo: steps per scored chunk (C)"),
          param_double("alpha", d.alpha, 0.0, 1e6, "ppo: weight of the sparse reward"),
          param_double("beta", d.beta, -1.0, 1e6, "ppo: weight of the score (-1: chunk / max_steps)")};
}

RlReward rl_reward(const std::string& name) {
  if (name == "sparse") return RlReward::kSparse;
  if (name == "dense") return RlReward::kDense;
  if (name == "ppo") return RlReward::kPpo;
  if (name == "dsrl") return RlReward::kDsrl;
  throw ConfigError("rl.reward: '" + name + "' is none of sparse, dense, ppo, dsrl");
}

RlEnvOptions rl_env_options(const Params& s) {
  RlEnvOptions o;
  o.tasks = s.get_strings("tasks");
  o.container = s.get_string("container");
  o.goal = s.get_string("goal");
  o.lift_height = s.get_double("lift_height");
  o.control_hz = s.get_double("control_hz");
  o.max_steps = static_cast<int>(s.get_int("max_steps"));
  o.max_translation = s.get_double("max_translation");
  o.terminate_on_success = s.get_bool("terminate_on_success");
  o.out_of_bounds = s.get_string("out_of_bounds");
  o.privileged = s.get_bool("privileged");
  o.cameras = s.get_strings("cameras");
  o.image_size = static_cast<int>(s.get_int("image_size"));
  o.reward = s.get_string("reward");
  o.scorer = s.get_string("scorer");
  o.chunk = static_cast<int>(s.get_int("chunk"));
  o.alpha = s.get_double("alpha");
  o.beta = s.get_double("beta");
  if (o.tasks.empty()) throw ConfigError("rl.tasks: name at least one target object");
  return o;
}

}  // namespace densereward
