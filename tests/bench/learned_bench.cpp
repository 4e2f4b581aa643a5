// The learned reward model's speed on one core: training samples per second, scoring frames per
// second through libtorch (`learned`) and through OpenCV DNN (`onnx`, the same network exported),
// and one MPC decision's 28 candidates scored in one batch call. Frames are 224 x 224 RGB noise
// (speed does not depend on content); the model is trained here for a few hundred samples first.
//   build/bin/learned_bench
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <filesystem>
#include <random>

#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "densereward/reward_trainer.h"
#include "densereward/scorer.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

struct Setup {
  Setup() : registry({DR_PLUGIN_DIR}), dir(fs::temp_directory_path() / "learned_bench") {
    fs::create_directories(dir);
    std::mt19937 rng(1);
    for (int i = 0; i < 240; ++i) {
      Image im;
      im.width = im.height = 224;
      im.pixels.resize(224 * 224 * 3);
      for (auto& p : im.pixels) p = static_cast<std::uint8_t>(rng());
      frames.push_back(std::move(im));
    }
    for (size_t i = 0; i < frames.size(); ++i) rewards.push_back(static_cast<float>(i) / frames.size());
    for (const std::string arch : {"v2", "v1"}) {
      auto t = trainer("arch: " + arch + ", epochs: 1, epoch_samples: 256");
      feed(*t);
      TrainingJob job;
      job.model_path = (dir / ("model_" + arch + ".pt")).string();
      if (!t->train(job)) std::abort();
      if (!t->export_model(job.model_path, "onnx", (dir / ("model_" + arch + ".onnx")).string())) std::abort();
    }
  }
  template <class I>
  PluginPtr<I> make(const std::string& slot, const std::string& block) {
    const PipelineConfig cfg =
        PipelineConfig::parse("schema_version: 1\n" + slot + ": {" + block + "}\n", "bench", dir.string(), {}, registry);
    const ConfigBlock& b = cfg.require(slot);
    return registry.create<I>(*b.factory, b.params);
  }
  PluginPtr<RewardTrainer> trainer(const std::string& keys) {
    return make<RewardTrainer>("trainer", "plugin: learned_trainer, threads: 1, " + keys);
  }
  void feed(RewardTrainer& t) {
    std::vector<ImageView> views;
    for (const Image& f : frames) views.push_back(f.view());
    TrainingEpisode e;
    e.instruction = "put the can in the bowl";
    e.frames = views;
    e.more_frames = {views};  // the second camera of v2 (v1 sees the first only)
    e.rewards = rewards;
    if (!t.add_episode(e)) std::abort();
  }
  // `n` inputs with two history frames each, of two cameras.
  std::vector<ScoreInput> inputs(size_t n) const {
    std::vector<ScoreInput> v(n);
    for (size_t i = 0; i < n; ++i) {
      v[i].instruction = "put the can in the bowl";
      v[i].history = {frames[i % 200].view(), frames[i % 200 + 4].view()};
      v[i].current = frames[i % 200 + 8].view();
      v[i].more = {CameraFrames{{frames[i % 200 + 16].view(), frames[i % 200 + 20].view()}, frames[i % 200 + 24].view()}};
    }
    return v;
  }
  PluginRegistry registry;
  fs::path dir;
  std::vector<Image> frames;
  std::vector<float> rewards;
};

Setup& setup() {
  static Setup s;
  return s;
}

void train(benchmark::State& state, const std::string& arch) {
  Setup& s = setup();
  auto t = s.trainer("arch: " + arch + ", epochs: 1, epoch_samples: 512");
  s.feed(*t);
  long samples = 0;
  for (auto _ : state) {
    TrainingJob job;
    job.model_path = (s.dir / "bench.pt").string();
    Result<TrainingResult> r = t->train(job);
    if (!r) state.SkipWithError(r.message().c_str());
    samples += 512;
  }
  state.SetItemsProcessed(samples);
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  state.counters["peak_rss_MB"] = static_cast<double>(u.ru_maxrss) / 1024.0;
}
void BM_TrainV2(benchmark::State& state) { train(state, "v2"); }
void BM_TrainV1(benchmark::State& state) { train(state, "v1"); }
BENCHMARK(BM_TrainV2)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TrainV1)->Unit(benchmark::kMillisecond)->Iterations(3);

void score(benchmark::State& state, const std::string& plugin, const std::string& file) {
  Setup& s = setup();
  auto scorer = s.make<Scorer>("scorer", "plugin: " + plugin + ", model: " + file);
  const auto in = s.inputs(static_cast<size_t>(state.range(0)));
  for (auto _ : state) {
    const auto r = scorer->score_batch(in);
    if (!r.front()) state.SkipWithError(r.front().message().c_str());
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_ScoreLearnedV2(benchmark::State& state) { score(state, "learned", "model_v2.pt"); }
void BM_ScoreOnnxV2(benchmark::State& state) { score(state, "onnx", "model_v2.onnx"); }
void BM_ScoreLearnedV1(benchmark::State& state) { score(state, "learned", "model_v1.pt"); }
void BM_ScoreOnnxV1(benchmark::State& state) { score(state, "onnx", "model_v1.onnx"); }
// 28: one MPC decision step; 64: a dataset batch; 1: a single service request.
BENCHMARK(BM_ScoreLearnedV2)->Arg(1)->Arg(28)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScoreOnnxV2)->Arg(1)->Arg(28)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScoreLearnedV1)->Arg(1)->Arg(28)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScoreOnnxV1)->Arg(1)->Arg(28)->Arg(64)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace densereward

BENCHMARK_MAIN();
