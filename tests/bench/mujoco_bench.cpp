// Speed of the MuJoCo backend and the renderer against MuJoCo used directly, on the default
// scene, in one run. Run with one rendering thread for per-core figures:
//   LP_NUM_THREADS=1 build/bin/mujoco_bench
#include <benchmark/benchmark.h>

#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/scene/world_factory.h"
#include "mujoco_backend.h"
#include "mujoco_renderer.h"

namespace densereward {
namespace {

struct Setup {
  Setup()
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/default.yaml", {}, registry)),
        factory(config.world()) {
    SceneInstance scene;
    world = factory.make(1, scene);
    physics = std::make_unique<MujocoBackend>(config.require("physics").params);
    if (!physics->build(world)) std::abort();
    physics->set_joint_targets(world.robot.home, VecX::Zero(7));
  }
  PluginRegistry registry;
  PipelineConfig config;
  WorldFactory factory;
  WorldSpec world;
  std::unique_ptr<MujocoBackend> physics;
};

Setup& setup() {
  static Setup s;
  return s;
}

void BM_MjStepDirect(benchmark::State& state) {
  const mjModel* m = setup().physics->model();
  mjData* d = mj_makeData(m);
  mj_copyData(d, m, setup().physics->data());
  for (auto _ : state) mj_step(m, d);
  state.SetItemsProcessed(state.iterations());
  mj_deleteData(d);
}
BENCHMARK(BM_MjStepDirect);

void BM_BackendStep(benchmark::State& state) {
  MujocoBackend& p = *setup().physics;
  for (auto _ : state) benchmark::DoNotOptimize(p.step(1));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BackendStep);

void BM_SaveRestore(benchmark::State& state) {
  MujocoBackend& p = *setup().physics;
  auto saved = p.save();
  for (auto _ : state) {
    auto s = p.save();
    benchmark::DoNotOptimize(p.restore(*saved));
  }
}
BENCHMARK(BM_SaveRestore);

void BM_Restore(benchmark::State& state) {
  MujocoBackend& p = *setup().physics;
  auto saved = p.save();
  for (auto _ : state) benchmark::DoNotOptimize(p.restore(*saved));
}
BENCHMARK(BM_Restore);

// Shadows, reflections, MSAA and skybox off: the settings the speed target is stated for.
Params fast_renderer_params() {
  Params p;
  p.set("shadows", false);
  p.set("reflections", false);
  p.set("multisample", std::int64_t{0});
  p.set("skybox", false);
  p.set("shadow_size", std::int64_t{1024});
  p.set("background", std::vector<double>{0.55, 0.6, 0.68});
  p.set("slices", std::int64_t{0});
  return p;
}

// The project's renderer: visual twin posed from the backend, one camera, RGB or RGB-D.
void render_bench(benchmark::State& state, bool with_depth) {
  Setup& s = setup();
  MujocoRenderer r(fast_renderer_params());
  if (!r.build(s.world, s.factory.cameras())) std::abort();
  std::vector<Pose> links, bodies;
  Image rgb;
  DepthImage depth;
  for (auto _ : state) {
    s.physics->poses(links, bodies);
    benchmark::DoNotOptimize(r.render(links, bodies, 0, rgb, with_depth ? &depth : nullptr));
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_RenderRgb(benchmark::State& state) { render_bench(state, false); }
void BM_RenderRgbd(benchmark::State& state) { render_bench(state, true); }
BENCHMARK(BM_RenderRgb)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderRgbd)->Unit(benchmark::kMillisecond)->UseRealTime();

// Both cameras at a scorer's input size (MPC's candidates), with the segments that size gets
// (slices 0) and with MuJoCo's 28: range(0) is the side, range(1) the slices.
void BM_RenderSmall(benchmark::State& state) {
  Setup& s = setup();
  Params p = fast_renderer_params();
  p.set("slices", static_cast<std::int64_t>(state.range(1)));
  MujocoRenderer r(p);
  std::vector<CameraSpec> cams = s.factory.cameras();
  for (CameraSpec& c : cams) c.width = c.height = static_cast<int>(state.range(0));
  if (!r.build(s.world, cams)) std::abort();
  std::vector<Pose> links, bodies;
  Image rgb;
  for (auto _ : state) {
    s.physics->poses(links, bodies);
    for (int cam = 0; cam < static_cast<int>(cams.size()); ++cam) benchmark::DoNotOptimize(r.render(links, bodies, cam, rgb, nullptr));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cams.size()));
  state.SetLabel(std::to_string(r.tessellation().slices) + " x " + std::to_string(r.tessellation().stacks) + " segments");
}
BENCHMARK(BM_RenderSmall)->Args({96, 0})->Args({96, 28})->Args({64, 0})->Args({64, 28})->Unit(benchmark::kMillisecond)->UseRealTime();

// MuJoCo's API drawing the renderer's own model in its own context: the plugin's overhead is
// the difference from BM_RenderRgb.
void BM_MujocoRenderTwinDirect(benchmark::State& state) {
  Setup& s = setup();
  MujocoRenderer r(fast_renderer_params());
  if (!r.build(s.world, s.factory.cameras())) std::abort();
  std::vector<Pose> links, bodies;
  Image warm;
  s.physics->poses(links, bodies);
  (void)r.render(links, bodies, 0, warm, nullptr);  // poses the twin once
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = 0;
  std::vector<unsigned char> rgb(224 * 224 * 3);
  const mjrRect vp{0, 0, 224, 224};
  const EglContext::Bound bound(r.egl());  // render() binds and releases it each time
  if (!bound.status()) std::abort();
  for (auto _ : state) {
    mjv_updateScene(r.model(), r.data(), r.options(), nullptr, &cam, mjCAT_ALL, r.scene());
    r.scene()->flags[mjRND_SHADOW] = 0;
    r.scene()->flags[mjRND_REFLECTION] = 0;
    r.scene()->flags[mjRND_SKYBOX] = 0;
    mjr_render(vp, r.scene(), r.gl_context());
    mjr_readPixels(rgb.data(), nullptr, vp, r.gl_context());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MujocoRenderTwinDirect)->Unit(benchmark::kMillisecond)->UseRealTime();

// MuJoCo's own renderer drawing the physics model directly (no twin), same size and settings.
void BM_MujocoRenderDirect(benchmark::State& state) {
  const mjModel* m = setup().physics->model();
  mjData* d = setup().physics->data();
  mj_forward(m, d);
  EglContext egl;
  if (!egl.create()) std::abort();
  const EglContext::Bound bound(egl);
  if (!bound.status()) std::abort();
  mjvScene scn;
  mjvOption opt;
  mjrContext con;
  mjvCamera cam;
  mjv_defaultScene(&scn);
  mjv_defaultOption(&opt);
  mjr_defaultContext(&con);
  mjv_defaultCamera(&cam);
  // The physics model has no offscreen settings of its own: match the twin's (no MSAA).
  mjModel* mm = mj_copyModel(nullptr, m);
  mjv_makeScene(mm, &scn, 2000);
  mm->vis.quality.offsamples = 0;
  mm->vis.global.fovy = 50;
  mjr_makeContext(mm, &con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  // The default config's exterior camera: at (1.3, 0.55, 0.95) looking at (0.38, 0, 0.18).
  cam.lookat[0] = 0.38;
  cam.lookat[2] = 0.18;
  cam.distance = 1.3198;
  cam.azimuth = -149.1;
  cam.elevation = -35.7;
  std::vector<unsigned char> rgb(224 * 224 * 3);
  const mjrRect vp{0, 0, 224, 224};
  for (auto _ : state) {
    mjv_updateScene(mm, d, &opt, nullptr, &cam, mjCAT_ALL, &scn);
    scn.flags[mjRND_SHADOW] = 0;
    scn.flags[mjRND_REFLECTION] = 0;
    scn.flags[mjRND_SKYBOX] = 0;
    mjr_render(vp, &scn, &con);
    mjr_readPixels(rgb.data(), nullptr, vp, &con);
  }
  state.SetItemsProcessed(state.iterations());
  mjr_freeContext(&con);
  mjv_freeScene(&scn);
  mj_deleteModel(mm);
}
BENCHMARK(BM_MujocoRenderDirect)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace densereward

BENCHMARK_MAIN();
