// `densereward config check` and `config show`.
#include <iostream>

#include "core/cli/commands.h"
#include "core/config/pipeline_config.h"
#include "core/workflows/check.h"

namespace densereward::cli {

int config_check(Context& ctx, const std::string& file) {
  const ConfigCheck c = check_config(ctx, file);
  for (const std::string& w : c.warnings) std::cerr << "warning: " << w << "\n";
  std::cout << file << ": ok (" << c.plugin_blocks << " plugin block" << (c.plugin_blocks == 1 ? "" : "s") << ", digest "
            << c.digest << ")\n";
  return 0;
}

int config_show(Context& ctx, const std::string& file) {
  PipelineConfig cfg = ctx.load(file);
  std::cout << "# effective config of " << file << " (digest " << cfg.digest() << ")\n"
            << cfg.effective_yaml();
  return 0;
}

}  // namespace densereward::cli
