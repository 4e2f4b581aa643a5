// CollisionScene (core/planning/collision_scene.h): collision verdicts of the shipped Panda among
// boxes, ignored and attached bodies.
#include "core/planning/collision_scene.h"

#include <gtest/gtest.h>

#include "unit/support/shipped_assets.h"

namespace densereward {
namespace {

using testing::box_body;
using testing::ik_top_down;
using testing::shipped_panda;
using testing::table_and_wall;

TEST(CollisionScene, HomeIsFreeAndAHandInTheTableIsNot) {
  CollisionScene scene(shipped_panda(), table_and_wall());
  EXPECT_TRUE(scene.is_valid(shipped_panda().spec().home, true));
  const VecX low = ik_top_down(Vec3(0.6, 0.3, 0.0));  // TCP at the table surface: fingertips inside it
  EXPECT_FALSE(scene.is_valid(low, true));
  EXPECT_NE(scene.first_collision(low).find("table"), std::string::npos) << scene.first_collision(low);
  EXPECT_TRUE(scene.is_valid(low, false));  // collisions off: only limits
  VecX out = shipped_panda().spec().home;
  out[0] = 3.5;
  EXPECT_FALSE(scene.is_valid(out, false));
}

TEST(CollisionScene, IgnoredAndAttachedBodies) {
  std::vector<BodySpec> bodies = table_and_wall();
  bodies.push_back(box_body("object", Vec3(0.5, -0.3, 0.025), Vec3(0.05, 0.05, 0.05)));
  CollisionScene scene(shipped_panda(), bodies);
  const VecX grasp = ik_top_down(Vec3(0.5, -0.3, 0.025));
  scene.set_gripper_opening(0.05);
  EXPECT_NE(scene.first_collision(grasp).find("object"), std::string::npos);
  scene.set_ignored({"object"});
  EXPECT_EQ(scene.first_collision(grasp), "");
  // Carried: the object follows the hand and now hits the wall when the hand is beside it.
  scene.set_ignored({});
  scene.attach("object", grasp);
  EXPECT_EQ(scene.first_collision(grasp), "");  // touching the table it stood on is allowed
  const VecX at_wall = ik_top_down(Vec3(0.45, 0.06, 0.2));
  EXPECT_NE(scene.first_collision(at_wall), "");
}

}  // namespace
}  // namespace densereward
