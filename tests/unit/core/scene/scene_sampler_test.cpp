// Scene sampling (core/scene/scene_sampler.h): scenes that are reproducible, separated, reachable
// and resting on the table; a clear error for an unplaceable scene.
#include "core/scene/scene_sampler.h"

#include <gtest/gtest.h>

#include "unit/support/shipped_assets.h"
#include "core/common/errors.h"
#include "core/scene/object_library.h"

namespace densereward {
namespace {

using testing::shipped_library;
using testing::shipped_panda;

SceneOptions options() {
  SceneOptions o;
  o.objects = {"can", "cup", "lemon", "mug", "banana", "pear", "donut"};
  o.containers = {"bowl", "plate", "basket"};
  o.distractors = 2;
  return o;
}

TEST(SceneSampler, SameSeedSameSceneOtherSeedOtherScene) {
  const SceneInstance a = sample_scene(options(), shipped_library(), shipped_panda(), 7);
  const SceneInstance b = sample_scene(options(), shipped_library(), shipped_panda(), 7);
  const SceneInstance c = sample_scene(options(), shipped_library(), shipped_panda(), 8);
  ASSERT_EQ(a.bodies.size(), b.bodies.size());
  for (size_t i = 0; i < a.bodies.size(); ++i)
    EXPECT_TRUE(a.bodies[i].pose.isApprox(b.bodies[i].pose, 0)) << a.bodies[i].name;
  EXPECT_EQ(a.instruction, b.instruction);
  bool differs = a.bodies.size() != c.bodies.size();
  for (size_t i = 0; !differs && i < a.bodies.size(); ++i)
    differs = !a.bodies[i].pose.isApprox(c.bodies[i].pose, 1e-9);
  EXPECT_TRUE(differs);
}

TEST(SceneSampler, PlacementsAreApartInsideTheWorkspaceAndOnTheTable) {
  const SceneOptions o = options();
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const SceneInstance s = sample_scene(o, shipped_library(), shipped_panda(), seed);
    std::vector<const BodySpec*> items;
    for (const auto& b : s.bodies)
      if (b.role == BodySpec::Role::kObject || b.role == BodySpec::Role::kContainer ||
          b.role == BodySpec::Role::kDistractor)
        items.push_back(&b);
    EXPECT_EQ(items.size(), 4u);  // container, target, two distractors
    for (const BodySpec* b : items) {
      const Vec3 p = b->pose.translation();
      EXPECT_GE(p.x(), o.workspace_x.x());
      EXPECT_LE(p.x(), o.workspace_x.y());
      EXPECT_GE(p.y(), o.workspace_y.x());
      EXPECT_LE(p.y(), o.workspace_y.y());
    }
    for (size_t i = 0; i < items.size(); ++i)
      for (size_t j = i + 1; j < items.size(); ++j)
        EXPECT_GT((items[i]->pose.translation() - items[j]->pose.translation()).head<2>().norm(), 0.05)
            << "seed " << seed;
    EXPECT_NE(s.instruction.find(shipped_library().object(s.target_kind, "").display_name), std::string::npos);
    EXPECT_NE(s.instruction.find(shipped_library().container(s.container_kind, "").display_name), std::string::npos);
  }
}

TEST(SceneSampler, ObjectRestsOnTheTable) {
  SceneOptions o = options();
  o.objects = {"lemon"};
  const SceneInstance s = sample_scene(o, shipped_library(), shipped_panda(), 3);
  for (const auto& b : s.bodies) {
    if (b.name == "object") {
      EXPECT_NEAR(b.pose.translation().z(), 0.03, 1e-9);
    }
  }
  EXPECT_NEAR(s.object_half_height, 0.03, 1e-9);
}

TEST(SceneSampler, UnplaceableSceneIsAClearError) {
  SceneOptions o = options();
  o.workspace_x = {0.5, 0.52};
  o.workspace_y = {0.0, 0.02};
  o.placement_tries = 5;
  try {
    sample_scene(o, shipped_library(), shipped_panda(), 1);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("after 5 tries (scene.placement_tries)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace densereward
