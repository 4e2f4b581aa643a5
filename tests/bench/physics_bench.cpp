// The three physics backends side by side on the default scene (arm holding its home pose, the
// sampled object resting on the table), in one run: each plugin's step() against the engine's
// own stepping loop on the same model (the plugin's overhead is the difference), and a full-state
// save + restore. One "step" is WorldSpec::timestep (2 ms) of simulated time on every engine;
// Simbody's error-controlled integrator takes as many internal steps as it needs for each.
//   build/bin/physics_bench
#include <benchmark/benchmark.h>

#include <type_traits>

#include "bullet_backend.h"
#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/scene/world_factory.h"
#include "mujoco_backend.h"
#include "simbody_backend.h"

namespace densereward {
namespace {

struct Setup {
  Setup()
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/default.yaml", {}, registry)),
        factory(config.world()) {
    SceneInstance scene;
    world = factory.make(1, scene);
  }
  template <class B>
  std::unique_ptr<B> settled() {
    auto b = std::make_unique<B>(options<B>());
    if (!b->build(world)) std::abort();
    b->set_joint_targets(world.robot.home, VecX::Zero(7));
    if (!b->step(250)) std::abort();  // 0.5 s: the object comes to rest
    return b;
  }
  template <class B>
  static auto options() {
    if constexpr (std::is_same_v<B, MujocoBackend>) return MujocoOptions{};
    else if constexpr (std::is_same_v<B, BulletBackend>) return BulletOptions{};
    else return SimbodyOptions{};
  }
  PluginRegistry registry;
  PipelineConfig config;
  WorldFactory factory;
  WorldSpec world;
};

Setup& setup() {
  static Setup s;
  return s;
}

template <class B>
void BM_PluginStep(benchmark::State& state) {
  auto b = setup().settled<B>();
  for (auto _ : state) benchmark::DoNotOptimize(b->step(1));
  state.SetItemsProcessed(state.iterations());
}

template <class B>
void BM_EngineStep(benchmark::State& state) {
  auto b = setup().settled<B>();
  if constexpr (std::is_same_v<B, MujocoBackend>) {
    for (auto _ : state) mj_step(b->model(), b->data());
  } else {
    for (auto _ : state) b->step_engine_only(1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <class B>
void BM_SaveRestore(benchmark::State& state) {
  auto b = setup().settled<B>();
  for (auto _ : state) {
    auto s = b->save();
    benchmark::DoNotOptimize(b->restore(*s));
  }
}

BENCHMARK_TEMPLATE(BM_EngineStep, MujocoBackend)->Name("mujoco/engine_step");
BENCHMARK_TEMPLATE(BM_PluginStep, MujocoBackend)->Name("mujoco/plugin_step");
BENCHMARK_TEMPLATE(BM_SaveRestore, MujocoBackend)->Name("mujoco/save_restore");
BENCHMARK_TEMPLATE(BM_EngineStep, BulletBackend)->Name("bullet/engine_step");
BENCHMARK_TEMPLATE(BM_PluginStep, BulletBackend)->Name("bullet/plugin_step");
BENCHMARK_TEMPLATE(BM_SaveRestore, BulletBackend)->Name("bullet/save_restore");
BENCHMARK_TEMPLATE(BM_EngineStep, SimbodyBackend)->Name("simbody/engine_step");
BENCHMARK_TEMPLATE(BM_PluginStep, SimbodyBackend)->Name("simbody/plugin_step");
BENCHMARK_TEMPLATE(BM_SaveRestore, SimbodyBackend)->Name("simbody/save_restore");

}  // namespace
}  // namespace densereward

BENCHMARK_MAIN();
