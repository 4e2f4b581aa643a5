// The exploration source on MuJoCo (configs/explore.yaml): episodes driven in MPC's action space,
// labelled with the phase-aware progress as it is, so that moving the hand away lowers the label;
// reproducible; and a step that does not fit the workspace refused up front.
#include <gtest/gtest.h>

#include "core/common/errors.h"
#include "core/episode/episode_runner.h"
#include "core/pipeline/plugin_set.h"
#include "integration/support/world_fixture.h"

namespace densereward {
namespace {

struct Explore {
  explicit Explore(std::vector<Override> overrides = {})
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/explore.yaml", std::move(overrides), registry)),
        factory(config.world()) {
    physics = testing::create_block<PhysicsBackend>(registry, config, "physics");
    renderer = testing::create_block<Renderer>(registry, config, "renderer");
    grasp = testing::create_block<GraspSampler>(registry, config, "grasp");
    planner = testing::create_block<MotionPlanner>(registry, config, "planner");
    const ConfigBlock& m = config.slot_list("modes").at(0);
    mode = registry.create<FailureMode>(*m.factory, m.params);
    curve = testing::create_with_defaults<RewardCurve>(registry, mode->curve(EpisodeRecord{}).curve);
  }
  EpisodeResult run(std::uint64_t seed) {
    EpisodeRunner runner(factory, episode_options(config.require("episode").extras));
    EpisodePlugins p{physics.get(), renderer.get(), grasp.get(), planner.get(), mode.get(), curve.get()};
    return runner.run(seed, "explore", p);
  }
  PluginRegistry registry;
  PipelineConfig config;
  WorldFactory factory;
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer;
  PluginPtr<GraspSampler> grasp;
  PluginPtr<MotionPlanner> planner;
  PluginPtr<FailureMode> mode;
  PluginPtr<RewardCurve> curve;
};

double distance(const FrameRecord& f) { return (f.ee_pose.translation() - f.object_pose.translation()).norm(); }

// Random steps only: wherever the hand moves away from the object before touching it, the label
// falls with the distance (the running maximum of `monotonic` would keep it).
TEST(Explore, TheLabelFallsWhenTheHandMovesAway) {
  Explore x({{"modes.0.goal_share_min", "0"}, {"modes.0.goal_share_max", "0"}});
  int falls = 0, away = 0;
  // Scenes until three steps have moved the hand away (how many a random walk makes differs with the
  // compiler's floating point: gcc's build finds them in seeds 1-3, clang's in more).
  for (std::uint64_t seed = 1; seed <= 8 && away < 3; ++seed) {
    const EpisodeResult r = x.run(seed);
    ASSERT_TRUE(r.accepted) << r.reject_reason;
    EXPECT_EQ(r.camera_names, (std::vector<std::string>{"exterior", "wrist"}));
    EXPECT_EQ(r.images.at(1).size(), r.record.frames.size()) << "both cameras every frame";
    EXPECT_NEAR(r.record.frame_dt, 0.05, 1e-9) << "20 Hz";
    const auto& f = r.record.frames;
    for (size_t t = 1; t < f.size(); ++t) {
      if (f[t].phase != Phase::kReach) break;
      const double gained = distance(f[t - 1]) - distance(f[t]);
      if (gained < -0.01 && f[t - 1].reward > 0.002) {  // a centimetre further away within one frame
        ++away;
        EXPECT_LT(f[t].reward, f[t - 1].reward) << "seed " << seed << " frame " << t;
        if (f[t].reward < f[t - 1].reward - 0.002) ++falls;
      }
      EXPECT_NEAR(f[t].reward, std::clamp(f[t].progress, 0.0, 1.0), 5e-4) << "the label is the progress as it is";
    }
  }
  EXPECT_GE(away, 3) << "random steps move the hand away from the object";
  EXPECT_EQ(falls, away);
}

// Goal-directed steps only: the hand closes in on the object in the MPC action space.
TEST(Explore, GoalDirectedStepsReachTheObjectAndAreReproducible) {
  Explore x({{"modes.0.goal_share_min", "1"}, {"modes.0.goal_share_max", "1"}});
  const EpisodeResult a = x.run(5), b = x.run(5);
  ASSERT_TRUE(a.accepted) << a.reject_reason;
  double closest = 1e9;
  for (const FrameRecord& f : a.record.frames) closest = std::min(closest, distance(f));
  EXPECT_LT(closest, 0.06) << "from " << distance(a.record.frames.front()) << " m";
  ASSERT_EQ(a.record.frames.size(), b.record.frames.size());
  for (size_t t = 0; t < a.record.frames.size(); ++t) EXPECT_EQ(a.record.frames[t].reward, b.record.frames[t].reward);
  EXPECT_EQ(a.images[0].back().pixels, b.images[0].back().pixels);
}

// Every episode heads for a decoy: goal-directed steps take the hand down to the object's height
// 15-25 cm beside it, where it closes on nothing; the label stays that of a reach that stopped
// short; without decoys the same scene's hand comes closer.
TEST(Explore, ADecoyTakesTheHandLowAwayFromTheObjectWithALowLabel) {
  Explore x({{"modes.0.goal_share_min", "1"}, {"modes.0.goal_share_max", "1"}, {"modes.0.decoy_share", "1"},
             {"modes.0.decoy_distance", "[0.15, 0.25]"}});
  Explore plain({{"modes.0.goal_share_min", "1"}, {"modes.0.goal_share_max", "1"}});
  for (std::uint64_t seed = 5; seed <= 6; ++seed) {
    const EpisodeResult r = x.run(seed);
    ASSERT_TRUE(r.accepted) << r.reject_reason;
    ASSERT_EQ(r.notes.count("decoy_distance"), 1u) << "seed " << seed;
    EXPECT_GE(r.notes.at("decoy_distance"), 0.0);
    EXPECT_LE(r.notes.at("decoy_distance"), 0.25 + 1e-9);
    const auto& f = r.record.frames;
    const double start = distance(f.front());
    double closest = 1e9, lowest = 1e9, top = 0;
    for (const FrameRecord& fr : f) {
      closest = std::min(closest, distance(fr));
      lowest = std::min(lowest, fr.ee_pose.translation().z() - fr.object_pose.translation().z());
      top = std::max(top, fr.reward);
      EXPECT_EQ(fr.phase, Phase::kReach) << "seed " << seed << ": the hand never takes the object";
    }
    EXPECT_LT(lowest, 0.05) << "seed " << seed << ": the hand comes down to the object's height";
    EXPECT_GT(closest, 0.09) << "seed " << seed << ": it stays beside the object (decoy 0.15-0.25 m away)";
    EXPECT_LT(top, 0.2 * (1 - 0.09 / start) + 1e-3) << "seed " << seed << ": the label of a reach that stopped short";
    bool closed = false;
    for (size_t t = 1; t < f.size(); ++t) closed = closed || f[t].gripper_opening < 0.5 * f.front().gripper_opening;
    EXPECT_TRUE(closed) << "seed " << seed << ": the gripper closes on nothing at the decoy";
    const EpisodeResult near = plain.run(seed);
    EXPECT_EQ(near.notes.count("decoy_distance"), 0u);
    double reached = 1e9;
    for (const FrameRecord& fr : near.record.frames) reached = std::min(reached, distance(fr));
    EXPECT_LT(reached + 0.05, closest) << "seed " << seed << ": without a decoy the same scene's hand comes closer";
  }
}

// Every episode's decoy is the container: goal-directed steps take the hand over the plate, down
// to the object's height, and the label stays that of a reach that stopped short, as where MPC's
// learned rows go to the plate instead of the object.
TEST(Explore, AContainerDecoyTakesTheHandToThePlateWithALowLabel) {
  Explore x({{"modes.0.goal_share_min", "1"},
             {"modes.0.goal_share_max", "1"},
             {"modes.0.decoy_share", "1"},
             {"modes.0.container_decoy_share", "1"}});
  for (std::uint64_t seed = 5; seed <= 6; ++seed) {
    const EpisodeResult r = x.run(seed);
    ASSERT_TRUE(r.accepted) << r.reject_reason;
    ASSERT_EQ(r.notes.count("decoy_container"), 1u) << "seed " << seed;
    const Vec3 plate = r.record.container_pose * r.record.container_centre;
    const auto& f = r.record.frames;
    const Vec3 obj = f.front().object_pose.translation();
    EXPECT_NEAR(r.notes.at("decoy_distance"), (plate - obj).head<2>().norm(), 1e-9);
    double over = 1e9, closest = 1e9, top = 0;
    for (const FrameRecord& fr : f) {
      const Vec3 ee = fr.ee_pose.translation();
      over = std::min(over, (ee - Vec3(plate.x(), plate.y(), obj.z())).norm());
      closest = std::min(closest, distance(fr));
      top = std::max(top, fr.reward);
    }
    EXPECT_LT(over, 0.06) << "seed " << seed << ": the hand comes down over the plate";
    EXPECT_GT(closest, 0.09) << "seed " << seed << ": and stays away from the object";
    EXPECT_LT(top, 0.2 * (1 - closest / distance(f.front())) + 1e-3)
        << "seed " << seed << ": a reach that stopped short";
  }
}

// What `generate` makes of the config: the error names the file, the block and the key.
TEST(Explore, AStepThatDoesNotFitTheWorkspaceIsRefusedNamingTheKey) {
  PluginRegistry registry({DR_PLUGIN_DIR});
  const PipelineConfig config = PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/explore.yaml",
                                                     {{"modes.0.step", "0.4"}}, registry);
  try {
    make_plugin_set(config, registry);
    FAIL() << "a 0.4 m step in a 0.6 m wide workspace was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("explore.yaml: in 'modes[0]'"), std::string::npos) << what;
    EXPECT_NE(what.find("step: 0.4"), std::string::npos) << what;
    EXPECT_NE(what.find("outside the workspace"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace densereward
