// The default pipeline's world, physics backend and renderer, loaded the way the CLI loads them.
#pragma once

#include <gtest/gtest.h>

#include "core/config/param_values.h"
#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/scene/world_factory.h"
#include "densereward/physics_backend.h"
#include "densereward/renderer.h"

namespace densereward::testing {

// A plugin made with every parameter at its default, the way a config naming only its plugin makes it.
template <class I>
PluginPtr<I> create_with_defaults(PluginRegistry& registry, const std::string& name) {
  const FactoryInfo& f = registry.resolve(I::kKind, name);
  Params p;
  for (const ParamSpec& s : f.params) {
    ParamValue v;
    std::string why;
    default_param_value(s, v, why);
    p.set(s.name, v);
  }
  return registry.create<I>(f, p);
}

// The plugin of a config's block `key` ("physics", "renderer", ...), made as the pipeline makes it.
template <class I>
PluginPtr<I> create_block(PluginRegistry& registry, const PipelineConfig& config, const std::string& key) {
  const ConfigBlock& b = config.require(key);
  return registry.create<I>(*b.factory, b.params);
}

struct DefaultPipeline {
  DefaultPipeline()
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/default.yaml", {}, registry)),
        factory(config.world()) {}

  PluginPtr<PhysicsBackend> physics() {
    const ConfigBlock& b = config.require("physics");
    return registry.create<PhysicsBackend>(*b.factory, b.params);
  }
  // The physics backend named `plugin` (defaults for its parameters), for tests run on every engine.
  PluginPtr<PhysicsBackend> physics(const std::string& plugin) {
    return create_with_defaults<PhysicsBackend>(registry, plugin);
  }
  PluginPtr<Renderer> renderer() {
    const ConfigBlock& b = config.require("renderer");
    return registry.create<Renderer>(*b.factory, b.params);
  }
  WorldSpec world(std::uint64_t seed) {
    SceneInstance s;
    return factory.make(seed, s);
  }

  PluginRegistry registry;
  PipelineConfig config;
  WorldFactory factory;
};

inline DefaultPipeline& pipeline() {
  static DefaultPipeline p;
  return p;
}

inline int body_index(const WorldSpec& w, const std::string& name) {
  for (size_t i = 0; i < w.bodies.size(); ++i)
    if (w.bodies[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace densereward::testing
