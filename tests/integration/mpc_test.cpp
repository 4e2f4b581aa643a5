// MPC on MuJoCo: the 28 candidates, the ideal row as the lower bound, the oracle steering the
// hand toward the object, the gripper toggle touching only the gripper, reproducible episodes.
#include <gtest/gtest.h>

#include "core/mpc/mpc_runner.h"
#include "world_fixture.h"

namespace densereward {
namespace {

struct Mpc {
  Mpc()
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/mpc.yaml",
                                    {parse_override("mpc.steps=3"), parse_override("mpc.episodes=1")}, registry)),
        factory(config.world()) {
    const ConfigBlock& p = config.require("physics");
    const ConfigBlock& r = config.require("renderer");
    physics = registry.create<PhysicsBackend>(*p.factory, p.params);
    renderer = registry.create<Renderer>(*r.factory, r.params);
    options = mpc_options(config.require("mpc").extras);
  }
  PluginPtr<Scorer> scorer(const std::string& name) {
    const FactoryInfo& f = registry.resolve("scorer", name);
    Params p;
    if (name == "random") p.set("seed", std::int64_t{3});
    return registry.create<Scorer>(f, p);
  }
  PluginRegistry registry;
  PipelineConfig config;
  WorldFactory factory;
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer;
  MpcOptions options;
};

TEST(Mpc, TwentyEightCandidates) {
  const auto c = mpc_candidates(0.05);
  ASSERT_EQ(c.size(), 28u);
  EXPECT_TRUE(c.back().toggle);
  for (size_t i = 0; i < 27; ++i) {
    EXPECT_FALSE(c[i].toggle);
    EXPECT_NEAR(c[i].delta.cwiseAbs().maxCoeff(), i == 13 ? 0.0 : 0.05, 1e-12);
    for (size_t j = 0; j < i; ++j) EXPECT_FALSE(c[i].delta.isApprox(c[j].delta)) << i << " " << j;
  }
}

TEST(Mpc, IdealIsTheLowerBoundAndTheOracleSteersTowardTheObject) {
  Mpc m;
  MpcRunner runner(m.factory, m.options, *m.physics, *m.renderer, "mujoco");
  const MpcEpisode ideal = runner.run("can", 1, nullptr);
  auto oracle = m.scorer("oracle");
  const MpcEpisode o = runner.run("can", 1, oracle.get());
  auto random = m.scorer("random");
  const MpcEpisode r = runner.run("can", 1, random.get());
  auto linear = m.scorer("time_linear");
  const MpcEpisode l = runner.run("can", 1, linear.get());
  EXPECT_EQ(ideal.start_distance, o.start_distance);  // identical starting states
  EXPECT_EQ(ideal.start_distance, r.start_distance);
  for (const MpcEpisode* e : {&o, &r, &l}) EXPECT_LE(ideal.d_min, e->d_min + 1e-9);
  EXPECT_LT(o.d_min, ideal.start_distance - 0.1) << "three oracle steps of 5 cm should close in by > 10 cm";
  ASSERT_EQ(o.steps.size(), 3u);
  EXPECT_EQ(o.frames.size(), 4u);
}

TEST(Mpc, GripperToggleChangesTheGripperAndNothingElse) {
  Mpc m;
  MpcRunner runner(m.factory, m.options, *m.physics, *m.renderer, "mujoco");
  const MpcEpisode ep = runner.run("cup", 2, nullptr);
  ASSERT_FALSE(ep.steps.empty());
  const MpcStep& first = ep.steps[0];
  const CandidateOutcome& still = first.candidates[13];  // zero translation
  const CandidateOutcome& toggle = first.candidates[27];
  EXPECT_LT((toggle.arm - still.arm).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_GT(still.opening - toggle.opening, 0.03);  // it closed the open gripper
}

TEST(Mpc, SameSeedSameEpisode) {
  Mpc m;
  MpcRunner runner(m.factory, m.options, *m.physics, *m.renderer, "mujoco");
  auto oracle = m.scorer("oracle");
  const MpcEpisode a = runner.run("lemon", 4, oracle.get());
  const MpcEpisode b = runner.run("lemon", 4, oracle.get());
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].chosen, b.steps[i].chosen);
    EXPECT_EQ(a.steps[i].distance, b.steps[i].distance);
  }
  EXPECT_EQ(a.frames.back().pixels, b.frames.back().pixels);
}

}  // namespace
}  // namespace densereward

namespace densereward {
namespace {

TEST(Mpc, AStepWhoseCandidatesAllFailEndsTheEpisodeWithAReason) {
  Mpc m;
  PluginRegistry fixtures({DR_FIXTURE_SCORER_DIR});
  auto flaky = fixtures.create<Scorer>(fixtures.resolve("scorer", "flaky"), Params{});  // fails on odd frames
  MpcRunner runner(m.factory, m.options, *m.physics, *m.renderer, "mujoco");
  const MpcEpisode ep = runner.run("can", 1, flaky.get());
  EXPECT_EQ(ep.failed_candidates, 28);
  ASSERT_EQ(ep.steps.size(), 1u);
  EXPECT_EQ(ep.steps[0].chosen, -1);
  EXPECT_EQ(ep.stopped, "every candidate of step 0 failed to score");
}

}  // namespace
}  // namespace densereward
