// A robosuite PickPlaceCan demo (the fixture's demo_2, recorded by robosuite itself) branched at a
// frame before its hand touches anything into a simulated miss on MuJoCo: the branch's record
// starts with the demo's own frames, its label carries on over the branch frame, the gripper
// closes in the air in simulation and the miss is accepted by the mode's own check; the same
// seed gives the same branch. The window a branch may start in, and what is refused.
#include "core/demos/demo_branch.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/common/errors.h"
#include "core/config/param_values.h"
#include "core/config/pipeline_config.h"
#include "core/episode/episode_runner.h"
#include "core/scene/world_factory.h"
#include "demo_fixture.h"
#include "densereward/label.h"

namespace densereward {
namespace {

using testing::config_error_of;
using testing::demos_dir;

LabelledDemo label(const std::string& env, const std::string& robosuite_env, const std::string& demo) {
  const std::string path = demos_dir() + "/" + env + "/demo.hdf5";
  const RobosuiteDemoFile file(path);
  DemoLabelOptions o;
  o.scene = robosuite_scene(robosuite_env);
  return label_demo(file.read(demo), path, o);
}

TEST(DemoBranch, TheWindowEndsBeforeTheHandFirstTouchesOrCloses) {
  const LabelledDemo d = label("pickplacecan", "PickPlaceCan", "demo_2");
  const BranchWindow w = branch_window(d, "demo_2");
  const EpisodeRecord& r = d.episode.record;
  ASSERT_GE(w.last, 1);
  EXPECT_LE(w.last, w.close);
  for (const char* type : {events::kContact, events::kCollision}) {
    if (const auto e = r.events.first(type)) {
      EXPECT_LT(w.last, e->frame) << type;
    }
  }
  for (int t = 0; t <= w.last; ++t) {
    EXPECT_FALSE(r.frames[static_cast<size_t>(t)].gripper_object_contact) << t;
    EXPECT_FALSE(r.frames[static_cast<size_t>(t)].robot_scene_contact) << t;
  }
  const int k = default_branch_frame(w);
  EXPECT_GT(k, 0);
  EXPECT_LE(k, w.last);
}

TEST(DemoBranch, AFrameOutsideTheWindowIsRefusedNamingTheWindow) {
  const LabelledDemo d = label("pickplacecan", "PickPlaceCan", "demo_2");
  const BranchWindow w = branch_window(d, "demo_2");
  const std::string e = config_error_of([&] { (void)branch_start(d, w.last + 1, "demo_0", 0.002, "'x.hdf5' demo_2"); });
  EXPECT_NE(e.find("'x.hdf5' demo_2: frame " + std::to_string(w.last + 1) + " cannot start a branch"), std::string::npos) << e;
  EXPECT_NE(e.find("frames 0.." + std::to_string(w.last)), std::string::npos) << e;
  EXPECT_NE(config_error_of([&] { (void)branch_start(d, -1, "demo_0", 0.002, "demo_2"); }), "");
}

TEST(DemoBranch, ALiftDemoHasNoContainerToBranchInto) {
  const LabelledDemo d = label("lift", "Lift", "demo_1");
  const std::string e = config_error_of([&] { (void)branch_window(d, "'lift.hdf5' demo_1"); });
  EXPECT_NE(e.find("'lift.hdf5' demo_1: its task has no container"), std::string::npos) << e;
}

struct Branching {
  Branching()
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/label_robosuite.yaml", {}, registry)) {
    const ConfigBlock& p = config.require("physics");
    const ConfigBlock& r = config.require("renderer");
    const ConfigBlock& pl = config.require("planner");
    physics = registry.create<PhysicsBackend>(*p.factory, p.params);
    renderer = registry.create<Renderer>(*r.factory, r.params);
    planner = registry.create<MotionPlanner>(*pl.factory, pl.params);
    for (const ConfigBlock& b : config.slot_list("modes"))
      if (b.label() == "miss") mode = registry.create<FailureMode>(*b.factory, b.params);
    const FactoryInfo& c = registry.resolve(RewardCurve::kKind, "mountain");
    Params defaults;
    for (const ParamSpec& s : c.params) {
      ParamValue v;
      std::string why;
      if (default_param_value(s, v, why)) defaults.set(s.name, v);
    }
    curve = registry.create<RewardCurve>(c, defaults);
    episode = episode_options(config.require("episode").extras);
    episode.grasp_views = 0;
  }
  EpisodeResult run(const LabelledDemo& d, int k, std::uint64_t seed) {
    const WorldFactory factory(config.world(), d.world.robot);
    const BranchWindow w = branch_window(d, "demo_2");
    const EpisodeStart start = branch_start(d, k, "demo_0", factory.timestep(), "demo_2");
    DemoGrasp grasp(d, w, k);
    EpisodePlugins plugins{physics.get(), renderer.get(), &grasp, planner.get(), mode.get(), curve.get()};
    return EpisodeRunner(factory, episode).run(seed, "miss", plugins, &start);
  }
  PluginRegistry registry;
  PipelineConfig config;
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer;
  PluginPtr<MotionPlanner> planner;
  PluginPtr<FailureMode> mode;
  PluginPtr<RewardCurve> curve;
  EpisodeOptions episode;
};

TEST(DemoBranch, AMissBranchKeepsTheDemosFramesAndMissesInSimulation) {
  const LabelledDemo d = label("pickplacecan", "PickPlaceCan", "demo_2");
  const EpisodeRecord& demo = d.episode.record;
  const int k = default_branch_frame(branch_window(d, "demo_2"));
  Branching b;
  ASSERT_TRUE(b.mode) << "configs/label_robosuite.yaml has no miss mode";
  const EpisodeResult ep = b.run(d, k, 7);
  ASSERT_TRUE(ep.accepted) << ep.reject_reason << ": " << ep.reject_detail;
  const EpisodeRecord& r = ep.record;
  EXPECT_EQ(ep.branch_frame, k);
  EXPECT_EQ(ep.branch_of, "demo_0");
  EXPECT_EQ(r.source, "robosuite");
  EXPECT_EQ(r.failure_mode, "miss");
  ASSERT_GT(r.frames.size(), static_cast<size_t>(k) + 20);
  // Frames 0..k are the demo's, their states and progress as labelled.
  for (int t = 0; t <= k; ++t) {
    const FrameRecord& a = r.frames[static_cast<size_t>(t)];
    const FrameRecord& e = demo.frames[static_cast<size_t>(t)];
    EXPECT_EQ(a.time, e.time) << t;
    EXPECT_EQ(a.progress, e.progress) << t;
    EXPECT_TRUE(a.joint_positions.isApprox(e.joint_positions, 1e-12)) << t;
  }
  // The simulation takes over at the demo's frame rate, from where the demo was.
  const FrameRecord& before = r.frames[static_cast<size_t>(k)];
  const FrameRecord& after = r.frames[static_cast<size_t>(k) + 1];
  EXPECT_NEAR(after.time - before.time, demo.frame_dt, 1e-9);
  EXPECT_LT((after.ee_pose.translation() - before.ee_pose.translation()).norm(), 0.02);
  EXPECT_LT((after.object_pose.translation() - before.object_pose.translation()).norm(), 0.005);
  EXPECT_NEAR(after.progress, before.progress, 0.03);  // the label carries on
  // The miss happens after the branch, the can is left where it stood, the label peaks there.
  const auto miss = r.events.first(events::kMissedGrasp);
  ASSERT_TRUE(miss);
  EXPECT_GT(miss->frame, k);
  EXPECT_FALSE(r.events.first(events::kLiftOff));
  EXPECT_EQ(ep.curve_anchors.at("failure"), miss->frame);
  double peak = 0;
  for (const FrameRecord& f : r.frames) peak = std::max(peak, f.reward);
  EXPECT_LT(peak, ProgressWeights{}.move_start);
  // The same seed gives the same branch.
  const EpisodeResult again = b.run(d, k, 7);
  ASSERT_EQ(again.record.frames.size(), r.frames.size());
  for (size_t t = 0; t < r.frames.size(); ++t) EXPECT_EQ(again.record.frames[t].reward, r.frames[t].reward) << t;
  EXPECT_TRUE(again.record.frames.back().object_pose.isApprox(r.frames.back().object_pose, 0.0));
}

}  // namespace
}  // namespace densereward
