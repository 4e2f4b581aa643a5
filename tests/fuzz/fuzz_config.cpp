// The YAML config loader on arbitrary text: a ConfigError naming the file, or a config; never a
// crash, a hang or another exception. Plugins are those of the build (DENSEREWARD_PLUGIN_PATH).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/common/errors.h"
#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"

using namespace densereward;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static PluginRegistry registry(PluginRegistry::default_search_dirs({}));
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const PipelineConfig cfg = PipelineConfig::parse(text, "fuzz.yaml", DENSEREWARD_FUZZ_CONFIG_DIR, {}, registry);
    (void)cfg.effective_yaml();
    (void)cfg.digest();
  } catch (const ConfigError&) {  // (PluginLoadError is one)
  }
  return 0;
}
