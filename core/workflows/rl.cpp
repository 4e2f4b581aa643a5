#include "core/workflows/rl.h"

#include "core/common/errors.h"

namespace densereward {

RlSession::RlSession(Context& ctx, const std::string& config) {
  // The scorer takes the scorer.KEY overrides; the config the rest.
  std::vector<std::string> config_overrides, scorer_overrides;
  for (const std::string& s : ctx.override_texts())
    (s.rfind("scorer.", 0) == 0 ? scorer_overrides : config_overrides).push_back(s);
  const PipelineConfig cfg = ctx.with_overrides(config_overrides).load(config);
  PluginRegistry& registry = ctx.registry();
  factory_ = std::make_unique<WorldFactory>(cfg.world());
  const RlEnvOptions o = rl_env_options(cfg.require("rl").extras);
  const EpisodeOptions episode = episode_options(cfg.require("episode").extras);
  const ConfigBlock& pb = cfg.require("physics");
  physics_name_ = pb.plugin;
  physics_ = registry.create<PhysicsBackend>(*pb.factory, pb.params);
  if (rl_reward(o.reward) != RlReward::kSparse) scorer_ = ctx.with_overrides(scorer_overrides).make_scorer(o.scorer);
  const bool renders = !o.cameras.empty() || (scorer_ && scorer_->needs_images());
  if (renders) {
    const ConfigBlock& rb = cfg.require("renderer");
    renderer_ = registry.create<Renderer>(*rb.factory, rb.params);
  }
  env_ = std::make_unique<RlEnv>(*factory_, o, episode, physics_.get(), renderer_.get(), scorer_.get(), o.scorer);
}

RlSession::~RlSession() = default;

}  // namespace densereward
