// The bench workflow (core/workflows/bench.h): its MPC and engine-alone tables, written whole.
#include "core/workflows/bench.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace densereward {
namespace {

TEST(BenchWorkflow, TimesMpcDecisionsForEveryInputAndWritesTheWholeTable) {
  Context ctx({DR_PLUGIN_DIR}, {"cameras.0.width=32", "cameras.0.height=32", "cameras.1.width=32", "cameras.1.height=32"});
  BenchOptions o;
  o.mpc = true;
  o.mpc_steps = 1;
  o.workers = {1};
  o.out_dir = ::testing::TempDir() + "bench_mpc";
  std::vector<std::string> lines;
  const BenchReport r = bench(ctx, std::string(DR_SOURCE_DIR) + "/configs/mpc.yaml", o,
                              [&](const std::string& line) { lines.push_back(line); });
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.text.find("LP_NUM_THREADS=0)"), std::string::npos) << r.text;  // as `mpc` draws
  EXPECT_NE(r.text.find("| one camera at its full size (exterior) | 1 |"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("| no images (oracle, baselines) | 1 |"), std::string::npos) << r.text;
  EXPECT_EQ(lines.size(), 3u);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/bench_mpc.json"));
}

TEST(BenchWorkflow, TimesTheEngineAndTheRendererAlone) {
  Context ctx({DR_PLUGIN_DIR}, {});
  BenchOptions o;
  o.alone_only = true;
  o.steps = 200;
  o.renders = 16;
  o.out_dir = ::testing::TempDir() + "bench_alone";
  const BenchReport r = bench(ctx, std::string(DR_SOURCE_DIR) + "/configs/default.yaml", o);
  EXPECT_NE(r.text.find("physics step "), std::string::npos) << r.text;
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/bench.json"));
}

}  // namespace
}  // namespace densereward
