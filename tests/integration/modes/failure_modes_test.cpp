// Every failure mode on real episodes of every physics backend (MuJoCo, Bullet, Simbody): the
// perturbation happened, the validity check accepts the episode and rejects a deliberately wrong
// one, and the reward curve has its shape at the right frames.
#include <gtest/gtest.h>

#include <map>
#include <memory>

#include "core/config/param_values.h"
#include "core/episode/episode_runner.h"
#include "densereward/curve_math.h"
#include "densereward/episode_checks.h"
#include "integration/support/world_fixture.h"

namespace densereward {
namespace {

struct AllModes {
  explicit AllModes(const std::string& physics_plugin)
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/all_modes.yaml",
                                    {{"physics.plugin", physics_plugin}}, registry)),
        factory(config.world()) {
    physics = testing::create_block<PhysicsBackend>(registry, config, "physics");
    renderer = testing::create_block<Renderer>(registry, config, "renderer");
    grasp = testing::create_block<GraspSampler>(registry, config, "grasp");
    planner = testing::create_block<MotionPlanner>(registry, config, "planner");
  }
  PluginPtr<FailureMode> mode(const std::string& name) {
    for (const ConfigBlock& b : config.slot_list("modes"))
      if (b.plugin == name) return registry.create<FailureMode>(*b.factory, b.params);
    ADD_FAILURE() << "no mode " << name;
    return nullptr;
  }
  PluginPtr<RewardCurve> curve(const std::string& name) {
    return testing::create_with_defaults<RewardCurve>(registry, name);
  }
  // The first accepted episode of a mode among a few seeds, with its default curve (run once per
  // mode: episodes are deterministic, and several tests look at the same one).
  const EpisodeResult& accepted(const std::string& name, FailureMode& m) {
    if (auto it = found.find(name); it != found.end()) return it->second;
    return found[name] = first_accepted(name, m);
  }
  EpisodeResult first_accepted(const std::string& name, FailureMode& m) {
    auto c = curve(m.curve(EpisodeRecord{}).curve);
    EpisodeRunner runner(factory, episode_options(config.require("episode").extras));
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      EpisodePlugins p{physics.get(), renderer.get(), grasp.get(), planner.get(), &m, c.get()};
      EpisodeResult r = runner.run(seed, name, p);
      if (r.accepted) return r;
    }
    ADD_FAILURE() << "no accepted " << name << " episode in seeds 1..8";
    return {};
  }
  PluginRegistry registry;
  PipelineConfig config;
  WorldFactory factory;
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer;
  PluginPtr<GraspSampler> grasp;
  PluginPtr<MotionPlanner> planner;
  std::map<std::string, EpisodeResult> found;
};

class FailureModes : public ::testing::TestWithParam<std::string> {
 protected:
  static AllModes& modes() {
    static std::map<std::string, std::unique_ptr<AllModes>> by_backend;
    auto& m = by_backend[GetParam()];
    if (!m) m = std::make_unique<AllModes>(GetParam());
    return *m;
  }
};

std::vector<double> rewards(const EpisodeRecord& r) {
  std::vector<double> out;
  for (const FrameRecord& f : r.frames) out.push_back(f.reward);
  return out;
}

// A mountain: rises to its peak at the failure frame, then only falls; never reaches 1.
void expect_mountain(const EpisodeRecord& r, int failure) {
  const auto v = rewards(r);
  ASSERT_GT(v.size(), static_cast<size_t>(failure));
  EXPECT_EQ(v[static_cast<size_t>(failure)], *std::max_element(v.begin(), v.end()));
  for (size_t t = 1; t <= static_cast<size_t>(failure); ++t) EXPECT_GE(v[t], v[t - 1]) << t;
  for (size_t t = static_cast<size_t>(failure) + 1; t < v.size(); ++t) EXPECT_LE(v[t], v[t - 1]) << t;
  EXPECT_LT(v.back(), v[static_cast<size_t>(failure)]);
  EXPECT_LT(v.back(), 1.0);
}

TEST_P(FailureModes, CollisionHitsTheSceneAndPeaksAtTheCollision) {
  auto mode = modes().mode("collision");
  const EpisodeResult& r = modes().accepted("collision", *mode);
  const auto hit = checks::frame_of(r.record, events::kCollision);
  ASSERT_TRUE(hit);
  bool scene = false;
  for (const FrameRecord& f : r.record.frames) scene = scene || f.robot_scene_contact;
  EXPECT_TRUE(scene || checks::displacement(r.record) > 0.005) << "the collision left no trace";
  EXPECT_LT(checks::max_rise(r.record), 0.03);
  expect_mountain(r.record, *hit);
  // A success episode is not a collision.
  auto success = modes().mode("success");
  const EpisodeResult& ok = modes().accepted("success", *success);
  // (Whether the success episode brushed the scene on its way depends on the engine: either it
  // has no collision, or its collision lifted the object.)
  const Verdict v = mode->validate(ok.record);
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.reason == "object lifted" || v.reason == "no collision") << v.reason;
}

TEST_P(FailureModes, MissClosesOnNothingAndLeavesTheObject) {
  auto mode = modes().mode("miss");
  const EpisodeResult& r = modes().accepted("miss", *mode);
  const auto missed = checks::frame_of(r.record, events::kMissedGrasp);
  ASSERT_TRUE(missed);
  EXPECT_LT(r.record.frames.back().gripper_opening, 0.01) << "the gripper should have closed fully";
  EXPECT_LT(checks::displacement(r.record), 0.01);
  expect_mountain(r.record, *missed);
  EpisodeRecord moved = r.record;
  moved.frames.back().object_pose.translation() += Vec3(0.05, 0, 0);
  EXPECT_EQ(mode->validate(moved).reason, "object moved");
}

TEST_P(FailureModes, FallDropsAHeldObjectAndPeaksAtTheDrop) {
  auto mode = modes().mode("fall");
  const EpisodeResult& r = modes().accepted("fall", *mode);
  const auto drop = checks::frame_of(r.record, events::kDrop);
  const auto move = checks::frame_of(r.record, events::kMoveStart);
  ASSERT_TRUE(drop && move);
  EXPECT_GE(checks::max_rise(r.record, *move, *drop), 0.08);
  EXPECT_LT(r.record.frames.back().object_pose.translation().z(),
            r.record.frames[static_cast<size_t>(*drop)].object_pose.translation().z() - 0.03);
  expect_mountain(r.record, *drop);
  EpisodeRecord no_drop = r.record;
  no_drop.events = EventLog();
  EXPECT_EQ(mode->validate(no_drop).reason, "object not dropped");
}

TEST_P(FailureModes, SmoothIsJitteryCompletesAndIsTheScaledSuccessCurve) {
  auto mode = modes().mode("smooth");
  const EpisodeResult& r = modes().accepted("smooth", *mode);
  auto success = modes().mode("success");
  const EpisodeResult& ok = modes().accepted("success", *success);
  auto jitter = [](const EpisodeRecord& e) {  // mean |second difference| of the joint commands
    double s = 0;
    int n = 0;
    for (size_t t = 2; t < e.frames.size(); ++t) {
      s += (e.frames[t].action.head(7) - 2 * e.frames[t - 1].action.head(7) + e.frames[t - 2].action.head(7)).cwiseAbs().sum();
      ++n;
    }
    return s / n;
  };
  EXPECT_GT(jitter(r.record), 2 * jitter(ok.record));
  const CurveRequest req = mode->curve(r.record);
  const double scale = req.values.at("scale");
  EXPECT_LT(scale, 1.0);
  std::vector<double> progress;
  for (const FrameRecord& f : r.record.frames) progress.push_back(f.progress);
  const auto base = curve_math::success_curve(progress, true);
  for (size_t t = 0; t < base.size(); ++t)
    EXPECT_NEAR(r.record.frames[t].reward, std::round(base[t] * scale * 1000) / 1000, 1e-9) << t;
  EXPECT_NEAR(r.record.frames.back().reward, std::round(scale * 1000) / 1000, 1e-9);
  EXPECT_LT(r.record.frames.back().reward, 1.0);
  EpisodeRecord untouched = r.record;
  untouched.events = EventLog();
  EXPECT_EQ(mode->validate(untouched).reason, "no gripper-object contact");
}

TEST_P(FailureModes, RecoverCollidesReplansAndDipsInsideTheCollision) {
  auto mode = modes().mode("recover");
  const EpisodeResult& r = modes().accepted("recover", *mode);
  const auto hit = checks::frame_of(r.record, events::kCollision);
  const auto replan = checks::frame_of(r.record, events::kReplan);
  ASSERT_TRUE(hit && replan && checks::frame_of(r.record, events::kRecovered));
  EXPECT_GE(*replan, *hit);
  EXPECT_LT(checks::final_distance_to_container(r.record), 0.08);
  const CurveRequest req = mode->curve(r.record);
  const int s = req.anchors.at("dip_start"), e = req.anchors.at("dip_end");
  const auto v = rewards(r.record);
  // The reward falls during the collision, its lowest point after it starts lies inside it, it
  // climbs again afterwards and ends penalised below 1.
  EXPECT_LT(v[static_cast<size_t>(e)], v[static_cast<size_t>(s)]);
  const int low = static_cast<int>(std::min_element(v.begin() + s, v.end()) - v.begin());
  EXPECT_GE(low, s);
  EXPECT_LE(low, e);
  EXPECT_GT(v.back(), v[static_cast<size_t>(e)]);
  EXPECT_NEAR(v.back(), 0.85, 1e-9);
  EpisodeRecord no_replan = r.record;
  EventLog events;
  for (const Event& ev : r.record.events.all())
    if (ev.type != events::kReplan) events.add(ev);
  no_replan.events = events;
  EXPECT_EQ(mode->validate(no_replan).reason, "no replan after the collision");
}

// Only success reaches 1: every failure mode's test above asserts its episode ends below 1
// (mountains, the scaled curve, the recovery penalty), so this one runs the success episode alone.
TEST_P(FailureModes, SuccessEndsAtOne) {
  auto mode = modes().mode("success");
  const EpisodeResult& r = modes().accepted("success", *mode);
  ASSERT_FALSE(r.record.frames.empty());
  EXPECT_EQ(r.record.frames.back().reward, 1.0);
  EXPECT_TRUE(mode->validate(r.record).accepted);
}

INSTANTIATE_TEST_SUITE_P(Engines, FailureModes, ::testing::Values("mujoco", "bullet", "simbody"),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
}  // namespace densereward
