#include <iostream>

#include "core/cli/commands.h"
#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/scene/world_factory.h"

namespace densereward::cli {
int config_check(Context& ctx, const std::string& file) {
  PipelineConfig cfg = ctx.load(file);
  // Creating each plugin once catches what only its constructor can judge (combinations of
  // values, files it must open).
  size_t n = 0;
  for (const ConfigBlock* b : cfg.plugin_blocks()) {
    try {
      PluginRegistry::check_creatable(*b->factory, b->params);
    } catch (const PluginLoadError& e) {
      throw ConfigError(file + ": in '" + b->slot + "': " + e.what());
    }
    ++n;
  }
  // The world as `generate` builds it before its first attempt (the same code): the robot's URDF,
  // meshes, joints and home pose, the object library and names, the cameras.
  const WorldFactory world(cfg.world());
  for (const std::string& w : world.library().warnings()) std::cerr << "warning: " << w << "\n";
  std::cout << file << ": ok (" << n << " plugin block" << (n == 1 ? "" : "s")
            << ", digest " << cfg.digest() << ")\n";
  return 0;
}

int config_show(Context& ctx, const std::string& file) {
  PipelineConfig cfg = ctx.load(file);
  std::cout << "# effective config of " << file << " (digest " << cfg.digest() << ")\n"
            << cfg.effective_yaml();
  return 0;
}

}  // namespace densereward::cli
