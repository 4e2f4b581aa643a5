#include "core/pipeline/plugin_set.h"

#include <type_traits>

#include "core/config/param_values.h"

namespace densereward {
namespace {

Params defaults_of(const FactoryInfo& f) {
  Params p;
  for (const ParamSpec& s : f.params) {
    ParamValue v;
    std::string why;
    if (!default_param_value(s, v, why))
      throw ConfigError("plugin '" + f.name + "' declares an unusable default for '" + s.name + "': " + why);
    p.set(s.name, v);
  }
  return p;
}

// A plugin of `block`; a constructor that refuses its parameters is a ConfigError naming the
// config file and the block, as `config check` says it.
template <class I>
PluginPtr<I> create(PluginRegistry& registry, const PipelineConfig& config, const ConfigBlock& block,
                    const FactoryInfo& factory, const Params& params) {
  try {
    return registry.create<I>(factory, params);
  } catch (const PluginLoadError& e) {
    throw ConfigError(config.source() + ": in '" + block.slot + "': " + e.what());
  }
}

}  // namespace

EpisodePlugins PluginSet::episode_plugins(int mode_index) {
  Mode& m = modes[static_cast<size_t>(mode_index)];
  return EpisodePlugins{physics.get(), renderer.get(), grasp.get(), planner.get(), m.mode.get(), m.curve.get()};
}

std::unique_ptr<PluginSet> make_plugin_set(const PipelineConfig& config, PluginRegistry& registry, bool grasp) {
  auto set = std::make_unique<PluginSet>();
  auto make = [&](const std::string& key, auto tag) {
    using I = typename decltype(tag)::type;
    const ConfigBlock& b = config.require(key);
    set->libraries.push_back({b.factory->library_path, b.factory->kind, b.factory->name});
    return create<I>(registry, config, b, *b.factory, b.params);
  };
  set->physics = make("physics", std::type_identity<PhysicsBackend>{});
  set->renderer = make("renderer", std::type_identity<Renderer>{});
  if (grasp) set->grasp = make("grasp", std::type_identity<GraspSampler>{});
  set->planner = make("planner", std::type_identity<MotionPlanner>{});
  for (const ConfigBlock& b : config.slot_list("modes")) {
    PluginSet::Mode m;
    m.name = b.label();
    set->libraries.push_back({b.factory->library_path, b.factory->kind, b.factory->name});
    m.mode = create<FailureMode>(registry, config, b, *b.factory, b.params);
    if (const ConfigBlock* c = b.child("curve")) {
      set->libraries.push_back({c->factory->library_path, c->factory->kind, c->factory->name});
      m.curve = create<RewardCurve>(registry, config, *c, *c->factory, c->params);
    } else {
      const std::string name = m.mode->curve(EpisodeRecord{}).curve;
      const FactoryInfo& f = registry.resolve(RewardCurve::kKind, name, "", "", b.slot + " (default curve)");
      set->libraries.push_back({f.library_path, f.kind, f.name});
      m.curve = registry.create<RewardCurve>(f, defaults_of(f));
    }
    set->modes.push_back(std::move(m));
  }
  return set;
}

}  // namespace densereward
