// One worker's plugin instances, made from a pipeline config: the physics backend, renderer,
// grasp sampler, planner, and every mode's failure mode with its reward curve (the config's
// choice or the curve the mode names). Nothing in a set is shared with another worker.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/config/pipeline_config.h"
#include "core/episode/episode_runner.h"
#include "core/pipeline/worker_process.h"
#include "core/plugin_loader/plugin_registry.h"

namespace densereward {

struct PluginSet {
  struct Mode {
    std::string name;
    PluginPtr<FailureMode> mode;
    PluginPtr<RewardCurve> curve;
  };
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer;
  PluginPtr<GraspSampler> grasp;
  PluginPtr<MotionPlanner> planner;
  std::vector<Mode> modes;
  std::vector<PluginLibrary> libraries;  // every plugin's library, for naming one that faults

  // The plugins one episode of mode `mode_index` runs with.
  EpisodePlugins episode_plugins(int mode_index);
};

// Creates every plugin the config names; throws ConfigError / PluginLoadError. Without `grasp`, the
// set has no grasp sampler and the config needs no grasp: section (episodes that bring their own
// grasp: an imported demonstration's branches, core/demos/demo_branch.h).
std::unique_ptr<PluginSet> make_plugin_set(const PipelineConfig& config, PluginRegistry& registry, bool grasp = true);

}  // namespace densereward
