// The default pipeline's world, physics backend and renderer, loaded the way the CLI loads them.
#pragma once

#include <gtest/gtest.h>

#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/scene/world_factory.h"
#include "densereward/physics_backend.h"
#include "densereward/renderer.h"

namespace densereward::testing {

struct DefaultPipeline {
  DefaultPipeline()
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/default.yaml", {}, registry)),
        factory(config) {}

  PluginPtr<PhysicsBackend> physics() {
    const ConfigBlock& b = config.require("physics");
    return registry.create<PhysicsBackend>(*b.factory, b.params);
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
