// Whole success episodes on MuJoCo: the grasp sampler's candidates touch the object's surface with
// opposed normals; phases start at the simulation events that define them; labels rise and end
// at 1.000; the same seed gives the same episode.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "core/episode/episode_runner.h"
#include "core/episode/plausibility.h"
#include "integration/support/world_fixture.h"

namespace densereward {
namespace {

using testing::pipeline;

struct Plugins {
  Plugins() {
    auto& pl = pipeline();
    auto make = [&](const std::string& key, auto tag) {
      using I = typename decltype(tag)::type;
      const ConfigBlock& b = pl.config.require(key);
      return pl.registry.create<I>(*b.factory, b.params);
    };
    physics = make("physics", std::type_identity<PhysicsBackend>{});
    renderer = make("renderer", std::type_identity<Renderer>{});
    grasp = make("grasp", std::type_identity<GraspSampler>{});
    planner = make("planner", std::type_identity<MotionPlanner>{});
    const ConfigBlock& m = pl.config.slot_list("modes").at(0);
    mode = pl.registry.create<FailureMode>(*m.factory, m.params);
    const ConfigBlock* c = m.child("curve");
    curve = pl.registry.create<RewardCurve>(*c->factory, c->params);
  }
  EpisodePlugins get() {
    return {physics.get(), renderer.get(), grasp.get(), planner.get(), mode.get(), curve.get()};
  }
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer;
  PluginPtr<GraspSampler> grasp;
  PluginPtr<MotionPlanner> planner;
  PluginPtr<FailureMode> mode;
  PluginPtr<RewardCurve> curve;
};

EpisodeResult first_accepted(Plugins& p, std::uint64_t& seed) {
  auto& pl = pipeline();
  EpisodeRunner runner(pl.factory, episode_options(pl.config.require("episode").extras));
  for (seed = 1; seed < 12; ++seed) {
    EpisodePlugins ep = p.get();
    EpisodeResult r = runner.run(seed, "success", ep);
    if (r.accepted) return r;
  }
  ADD_FAILURE() << "no accepted success episode in seeds 1..11";
  return {};
}

// The antipodal sampler's answer for a box of `size` at a known, yawed pose, seen by three cameras.
Result<std::vector<GraspCandidate>> sample_box(const Vec3& size, Pose& pose) {
  auto& pl = pipeline();
  WorldSpec world = pl.world(5);
  const int obj = testing::body_index(world, "object");
  BodySpec& box = world.bodies[static_cast<size_t>(obj)];
  box.pose = Pose(Eigen::Translation3d(0.5, 0.1, size.z() / 2) * Eigen::AngleAxisd(0.4, Vec3::UnitZ()));
  pose = box.pose;
  box.geoms.clear();
  Geometry g;
  g.type = Geometry::Type::kBox;
  g.size = size;
  box.geoms.push_back(g);
  std::vector<CameraSpec> cams;
  for (int i = 0; i < 3; ++i) {
    CameraSpec c;
    c.name = "v" + std::to_string(i);
    c.width = c.height = 128;
    const double az = 2 * M_PI * i / 3 + 0.3;
    c.position = box.pose.translation() + 0.45 * Vec3(0.64 * std::cos(az), 0.64 * std::sin(az), 0.77);
    c.target = box.pose.translation();
    cams.push_back(c);
  }
  auto renderer = pl.renderer();
  if (Status st = renderer->build(world, cams); !st) return st;
  auto physics = pl.physics();
  if (Status st = physics->build(world); !st) return st;
  std::vector<Pose> links, bodies;
  physics->poses(links, bodies);
  std::vector<Pose> hidden = bodies;
  hidden[static_cast<size_t>(obj)].translation().z() -= 50;
  GraspRequest req;
  std::vector<Image> rgb(3);
  std::vector<DepthImage> depth(3), without(3);
  std::vector<std::vector<std::uint8_t>> masks(3);
  for (int i = 0; i < 3; ++i) {
    Image scratch;
    if (Status st = renderer->render(links, bodies, i, rgb[i], &depth[i]); !st) return st;
    if (Status st = renderer->render(links, hidden, i, scratch, &without[i]); !st) return st;
    for (size_t k = 0; k < depth[i].metres.size(); ++k)
      masks[i].push_back(without[i].metres[k] - depth[i].metres[k] > 0.002f ? 1 : 0);
    req.views.push_back({rgb[i].view(), depth[i].metres.data(), masks[i].data(), renderer->intrinsics(i),
                         renderer->camera_pose(i)});
  }
  const ConfigBlock& b = pl.config.require("grasp");
  auto sampler = pl.registry.create<GraspSampler>(*b.factory, b.params);
  return sampler->sample(req);
}

// A box wider than the gripper opens on every side: "no grasp", with which condition the samples
// failed (the episode's rejection detail), not an empty answer.
TEST(GraspSampler, AnObjectWithNoGraspSaysWhy) {
  Pose pose;
  auto candidates = sample_box(Vec3(0.12, 0.12, 0.05), pose);
  ASSERT_FALSE(candidates.is_ok());
  const std::string why = candidates.message();
  EXPECT_EQ(why.rfind(GraspSampler::kNoGrasp, 0), 0u) << why;
  EXPECT_NE(why.find("had no point opposite within the"), std::string::npos) << why;
  EXPECT_NE(why.find("m opening and the 20 degree friction cone"), std::string::npos) << why;
}

TEST(GraspSampler, CandidatesTouchTheSurfaceWithOpposedNormals) {
  // A 5 cm box at a known pose, yawed.
  Pose pose;
  auto candidates = sample_box(Vec3(0.05, 0.05, 0.05), pose);
  ASSERT_TRUE(candidates.is_ok()) << candidates.message();
  ASSERT_GE(candidates->size(), 3u);
  const Pose inv = pose.inverse();
  for (const GraspCandidate& c : *candidates) {
    // The two finger contacts: the grasp centre +- half the object's width along the closing axis.
    const Vec3 y = c.pose.linear().col(1);
    const Vec3 centre = inv * c.pose.translation();
    const Vec3 dir = inv.linear() * y;
    // Where the closing line enters and leaves the box (slab intersection in the box frame).
    double t_in = -1e9, t_out = 1e9;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(dir[k]) < 1e-9) continue;
      const double a = (-0.025 - centre[k]) / dir[k], bb = (0.025 - centre[k]) / dir[k];
      t_in = std::max(t_in, std::min(a, bb));
      t_out = std::min(t_out, std::max(a, bb));
    }
    ASSERT_LT(t_in, t_out) << "the closing line misses the box";
    const Vec3 p1 = centre + t_in * dir, p2 = centre + t_out * dir;
    auto normal = [](const Vec3& p) {  // outward normal of the face the point is on
      int k = 0;
      p.cwiseAbs().maxCoeff(&k);
      Vec3 n = Vec3::Zero();
      n[k] = p[k] > 0 ? 1 : -1;
      return n;
    };
    EXPECT_LT(normal(p1).dot(normal(p2)), -0.99) << "contacts on faces that are not opposed";
    // The sampler's 20 degree cone applies to estimated normals; allow 5 degrees of estimation error.
    EXPECT_GT(std::abs(normal(p1).dot(dir)), std::cos(25.0 * M_PI / 180.0)) << "closing axis outside the friction cone";
    // The grasp centre lies inside the object (the fingers meet the surface on both sides).
    EXPECT_LT(centre.cwiseAbs().maxCoeff(), 0.025 + 1e-3);
    EXPECT_LT(t_out - t_in, c.width) << "the opening does not span the object";
    EXPECT_GT(-c.pose.linear().col(2).z(), 0.5) << "approach not from above";
  }
}

TEST(Episode, PhasesStartAtTheirEventsAndLabelsRiseToOne) {
  Plugins p;
  std::uint64_t seed = 0;
  const EpisodeResult r = first_accepted(p, seed);
  const auto& f = r.record.frames;
  ASSERT_GT(f.size(), 40u);
  EXPECT_EQ(r.images.size(), 2u);
  EXPECT_EQ(r.images[0].size(), f.size());
  for (const char* e : {events::kContact, events::kLiftOff, events::kMoveStart, events::kPlaceEnter, events::kRelease})
    ASSERT_TRUE(r.record.events.first(e).has_value()) << e;
  auto starts = [&](const char* event, Phase phase) {
    const int k = r.record.events.first(event)->frame;
    ASSERT_GT(k, 0);
    EXPECT_EQ(f[static_cast<size_t>(k)].phase, phase) << event;
    EXPECT_LT(static_cast<int>(f[static_cast<size_t>(k - 1)].phase), static_cast<int>(phase)) << event;
  };
  starts(events::kContact, Phase::kGrasp);
  starts(events::kLiftOff, Phase::kLift);
  starts(events::kMoveStart, Phase::kMove);
  starts(events::kPlaceEnter, Phase::kPlace);
  // The simulation facts behind the events.
  const int contact = r.record.events.first(events::kContact)->frame;
  EXPECT_TRUE(f[static_cast<size_t>(contact)].gripper_object_contact);
  const int lift = r.record.events.first(events::kLiftOff)->frame;
  EXPECT_FALSE(f[static_cast<size_t>(lift)].object_table_contact);
  for (size_t t = 1; t < f.size(); ++t) EXPECT_GE(f[t].reward, f[t - 1].reward) << t;
  EXPECT_DOUBLE_EQ(f.back().reward, 1.0);
  EXPECT_LT(f[static_cast<size_t>(contact)].reward, 0.5);
  for (const FrameRecord& fr : f) EXPECT_DOUBLE_EQ(fr.reward, std::round(fr.reward * 1000) / 1000);
  // Progress is measured, not a time ramp: it stalls while the gripper closes, against the
  // fastest rise of the reach before it.
  double reach_rise = 0;
  for (int t = 2; t <= contact; ++t)
    reach_rise = std::max(reach_rise, f[static_cast<size_t>(t)].progress - f[static_cast<size_t>(t - 2)].progress);
  EXPECT_GT(reach_rise, 0.0);
  EXPECT_LT(f[static_cast<size_t>(contact + 2)].progress - f[static_cast<size_t>(contact)].progress, 0.5 * reach_rise);
}

TEST(Episode, SameSeedSameEpisode) {
  Plugins p;
  std::uint64_t seed = 0;
  const EpisodeResult a = first_accepted(p, seed);
  auto& pl = pipeline();
  EpisodeRunner runner(pl.factory, episode_options(pl.config.require("episode").extras));
  Plugins q;
  EpisodePlugins ep = q.get();
  const EpisodeResult b = runner.run(seed, "success", ep);
  ASSERT_TRUE(b.accepted);
  ASSERT_EQ(a.record.frames.size(), b.record.frames.size());
  for (size_t t = 0; t < a.record.frames.size(); ++t) {
    EXPECT_EQ(a.record.frames[t].reward, b.record.frames[t].reward);
    EXPECT_EQ(a.record.frames[t].joint_positions, b.record.frames[t].joint_positions);
    EXPECT_EQ(a.images[0][t].pixels, b.images[0][t].pixels);
  }
  EXPECT_EQ(a.record.instruction, b.record.instruction);
}

// The default backend with an engine fault injected: from `from` seconds on, the target object's
// reported pose is moved by offset(t - from), as if an impulse out of nowhere had launched it or
// it had fallen through the table. Everything else passes through to the real engine.
class InjectedFault final : public PhysicsBackend {
 public:
  InjectedFault(PhysicsBackend& real, double from, std::function<Vec3(double)> offset)
      : real_(real), from_(from), offset_(std::move(offset)) {}
  Status build(const WorldSpec& w) override {
    for (size_t i = 0; i < w.bodies.size(); ++i)
      if (w.bodies[i].role == BodySpec::Role::kObject) {
        object_ = static_cast<int>(i);
        name_ = w.bodies[i].name;
      }
    return real_.build(w);
  }
  Status step(int n) override { return real_.step(n); }
  [[nodiscard]] double time() const override { return real_.time(); }
  void set_joint_targets(const VecX& q, const VecX& v) override { real_.set_joint_targets(q, v); }
  void set_gripper(double opening, double force) override { real_.set_gripper(opening, force); }
  [[nodiscard]] RobotState robot_state() const override { return real_.robot_state(); }
  Status set_robot_configuration(const VecX& q, double opening) override {
    return real_.set_robot_configuration(q, opening);
  }
  [[nodiscard]] Result<Pose> body_pose(const std::string& name) const override {
    Result<Pose> p = real_.body_pose(name);
    if (p && name == name_ && time() > from_) {
      Pose moved = *p;
      moved.translation() += offset_(time() - from_);
      return moved;
    }
    return p;
  }
  void poses(std::vector<Pose>& links, std::vector<Pose>& bodies) const override {
    real_.poses(links, bodies);
    if (object_ >= 0 && time() > from_) bodies[static_cast<size_t>(object_)].translation() += offset_(time() - from_);
  }
  [[nodiscard]] std::vector<Contact> contacts() const override { return real_.contacts(); }

 private:
  PhysicsBackend& real_;
  double from_;
  std::function<Vec3(double)> offset_;
  int object_ = -1;
  std::string name_;
};

// A resting object launched upwards at 3 m/s with no robot link on it, or found under the table:
// the episode is rejected under the plausibility check's stable key, with the numbers in the
// detail; without the fault, the same seed is accepted (first_accepted).
TEST(Episode, AnInjectedLaunchOrFallThroughTheTableIsRejected) {
  Plugins p;
  std::uint64_t seed = 0;
  const EpisodeResult clean = first_accepted(p, seed);
  ASSERT_TRUE(clean.accepted);
  const double from = clean.record.frames.back().time - 0.2;  // released, resting in the container
  auto& pl = pipeline();
  EpisodeRunner runner(pl.factory, episode_options(pl.config.require("episode").extras));
  const auto run_with = [&](std::function<Vec3(double)> offset) {
    Plugins q;
    InjectedFault faulty(*q.physics, from, std::move(offset));
    EpisodePlugins ep = q.get();
    ep.physics = &faulty;
    return runner.run(seed, "success", ep);
  };
  const EpisodeResult launched = run_with([](double t) { return Vec3(0, 0, 3 * t - 0.5 * 9.81 * t * t); });
  EXPECT_FALSE(launched.accepted);
  EXPECT_EQ(launched.reject_reason, implausible::kEnergy) << launched.reject_detail;
  EXPECT_NE(launched.reject_detail.find("J/kg gained"), std::string::npos) << launched.reject_detail;
  const EpisodeResult sunk = run_with([](double) { return Vec3(0, 0, -0.5); });
  EXPECT_FALSE(sunk.accepted);
  EXPECT_EQ(sunk.reject_reason, implausible::kTunnelled) << sunk.reject_detail;
  EXPECT_NE(sunk.reject_detail.find("m below the top"), std::string::npos) << sunk.reject_detail;
}

}  // namespace
}  // namespace densereward
