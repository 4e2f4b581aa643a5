// The RL workflow: an environment (core/rl/rl_env.h) made from a pipeline config, owning what it
// runs on: the config's physics backend, its renderer when a camera is rendered, and the scorer of
// rl.scorer (its keys from the context's `scorer.KEY` overrides). Python's densereward.Env and
// `densereward bench --rl` open environments through it.
#pragma once

#include <memory>
#include <string>

#include "core/rl/rl_env.h"
#include "core/workflows/context.h"

namespace densereward {

class RlSession {
 public:
  // Throws ConfigError for a bad config, plugin or scorer key.
  RlSession(Context& ctx, const std::string& config);
  ~RlSession();
  RlSession(const RlSession&) = delete;
  RlSession& operator=(const RlSession&) = delete;

  [[nodiscard]] RlEnv& env() { return *env_; }
  [[nodiscard]] const std::string& physics_name() const { return physics_name_; }

 private:
  std::unique_ptr<WorldFactory> factory_;
  PluginPtr<PhysicsBackend> physics_;
  PluginPtr<Renderer> renderer_;
  PluginPtr<Scorer> scorer_;
  std::string physics_name_;
  std::unique_ptr<RlEnv> env_;
};

}  // namespace densereward
