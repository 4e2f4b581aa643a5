#include "core/workflows/check.h"

#include "core/config/pipeline_config.h"
#include "core/episode/episode_options.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/rl/rl_env_options.h"
#include "core/scene/world_factory.h"

namespace densereward {

ConfigCheck check_config(Context& ctx, const std::string& file) {
  const PipelineConfig cfg = ctx.load(file);
  ConfigCheck out;
  for (const ConfigBlock* b : cfg.plugin_blocks()) {
    try {
      PluginRegistry::check_creatable(*b->factory, b->params);
    } catch (const PluginLoadError& e) {
      throw ConfigError(file + ": in '" + b->slot + "': " + e.what());
    }
    ++out.plugin_blocks;
  }
  const WorldFactory world(cfg.world());  // the same code `generate` builds its world with
  check_frame_rate(episode_options(cfg.require("episode").extras), world.control_hz());
  out.warnings = world.library().warnings();
  if (const ConfigBlock* rl = cfg.slot("rl"))
    for (std::string& w : rl_reward_warnings(rl_env_options(rl->extras))) out.warnings.push_back(std::move(w));
  out.digest = cfg.digest();
  return out;
}

}  // namespace densereward
