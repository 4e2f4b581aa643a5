#include "core/workflows/context.h"

#include <filesystem>

#include "core/common/errors.h"

namespace fs = std::filesystem;

namespace densereward {

Context::Context(std::vector<std::string> plugin_paths, std::vector<std::string> overrides)
    : plugin_paths_(std::move(plugin_paths)), override_texts_(std::move(overrides)) {
  for (const std::string& s : override_texts_) overrides_.push_back(parse_override(s));
}

PluginRegistry& Context::registry() {
  if (!registry_) {
    registry_ = std::make_shared<PluginRegistry>(PluginRegistry::default_search_dirs(plugin_paths_));
    registry_->set_named_first(named_first);
  }
  return *registry_;
}

PipelineConfig Context::load(const std::string& file) { return PipelineConfig::load(file, overrides_, registry()); }

Context Context::with_overrides(std::vector<std::string> overrides) {
  Context c(plugin_paths_, std::move(overrides));
  // Made now if it was not yet, so that both contexts share it: the factories of a config loaded
  // through the new context must outlive it (they did not when the registry was made there).
  registry();
  c.registry_ = registry_;
  c.worker_executable = worker_executable;
  c.stop = stop;
  return c;
}

PluginPtr<Scorer> Context::make_scorer(const std::string& name, const std::vector<std::string>& together) {
  std::vector<Override> overrides{{"scorer.plugin", name}};
  PluginRegistry& reg = registry();
  auto declares = [&](const std::string& scorer, const std::string& key) {
    for (const ParamSpec& s : reg.resolve("scorer", scorer).params)
      if (s.name == key) return true;
    return false;
  };
  for (size_t i = 0; i < overrides_.size(); ++i) {
    const Override& o = overrides_[i];
    const std::string prefix = "scorer.";
    if (together.size() > 1 && o.path.rfind(prefix, 0) == 0) {
      const std::string key = o.path.substr(prefix.size(), o.path.find('.', prefix.size()) - prefix.size());
      bool anyone = false;
      for (const std::string& other : together) anyone = anyone || (other != "ideal" && declares(other, key));
      if (!anyone) {
        std::string names;
        for (const std::string& other : together) names += (names.empty() ? "" : ", ") + other;
        throw ConfigError("--set " + override_texts_[i] + ": no scorer of this command (" + names +
                          ") has the key '" + key + "'");
      }
      if (!declares(name, key)) continue;
    }
    overrides.push_back(o);
  }
  const ConfigBlock b = PipelineConfig::block("scorer", overrides, "--scorer " + name, fs::current_path().string(), reg);
  return reg.create<Scorer>(*b.factory, b.params);
}

PluginPtr<RewardTrainer> Context::make_trainer(const std::string& name, const std::vector<Override>& extra,
                                               Params* params) {
  std::vector<Override> overrides{{"trainer.plugin", name}};
  overrides.insert(overrides.end(), overrides_.begin(), overrides_.end());
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  PluginRegistry& reg = registry();
  const ConfigBlock b = PipelineConfig::block("trainer", overrides, "--trainer " + name, fs::current_path().string(), reg);
  if (params != nullptr) *params = b.params;
  return reg.create<RewardTrainer>(*b.factory, b.params);
}

}  // namespace densereward
