// The OMPL planner plugin: collision-free paths checked densely, limits respected, determinism
// (the search bounded by collision checks), planning through obstacles when asked, straight lines.
#include <gtest/gtest.h>

#include "unit/support/plugin_test_util.h"
#include "unit/support/shipped_assets.h"
#include "core/planning/collision_scene.h"

namespace densereward {
namespace {

using testing::ik_top_down;
using testing::make_plugin;
using testing::shipped_panda;
using testing::table_and_wall;

TEST(OmplPlanner, PathAroundAWallIsCollisionFreeWhenCheckedDensely) {
  CollisionScene scene(shipped_panda(), table_and_wall());
  auto planner = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  r.start = ik_top_down(Vec3(0.45, -0.25, 0.15));
  r.goal = ik_top_down(Vec3(0.45, 0.25, 0.15));
  r.seed = 3;
  ASSERT_FALSE(scene.is_valid(r.start + 0.5 * (r.goal - r.start), true)) << "the wall should block the straight path";
  auto t = planner->plan(scene, r);
  ASSERT_TRUE(t.is_ok()) << t.message();
  ASSERT_GT(t->positions.size(), 2u);
  EXPECT_TRUE(t->positions.front().isApprox(r.start));
  EXPECT_TRUE(t->positions.back().isApprox(r.goal));
  for (size_t i = 0; i + 1 < t->positions.size(); ++i) {
    const VecX& a = t->positions[i];
    const VecX& b = t->positions[i + 1];
    const int steps = std::max(1, static_cast<int>((b - a).cwiseAbs().maxCoeff() / 0.002));
    for (int k = 0; k <= steps; ++k) {
      const VecX q = a + (b - a) * (static_cast<double>(k) / steps);
      ASSERT_TRUE(scene.is_valid(q, true)) << "collision at sample " << i << ": " << scene.first_collision(q);
    }
    // Joint velocity limits (default 2 rad/s scaled by velocity_scale 0.5), with rounding room.
    const double dt = t->times[i + 1] - t->times[i];
    ASSERT_GT(dt, 0);
    EXPECT_LE(((b - a) / dt).cwiseAbs().maxCoeff(), 1.0 * 1.02) << i;
  }
}

TEST(OmplPlanner, SameRequestSameTrajectory) {
  CollisionScene scene(shipped_panda(), table_and_wall());
  auto p1 = make_plugin<MotionPlanner>("ompl");
  auto p2 = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  r.start = ik_top_down(Vec3(0.45, -0.25, 0.15));
  r.goal = ik_top_down(Vec3(0.45, 0.25, 0.15));
  r.seed = 11;
  auto a = p1->plan(scene, r);
  (void)p2->plan(scene, PlanRequest{r.start, r.goal, true, false, 1.0, {}, {}, 99});  // other history
  auto b = p2->plan(scene, r);
  ASSERT_TRUE(a.is_ok() && b.is_ok()) << (a ? "" : a.message()) << " / " << (b ? "" : b.message());
  ASSERT_EQ(a->positions.size(), b->positions.size());
  for (size_t i = 0; i < a->positions.size(); ++i) EXPECT_EQ(a->positions[i], b->positions[i]);
}

// The search is bounded by collision checks, not seconds: it gives up at the same point on any
// machine, however busy, and says which bound ended it.
TEST(OmplPlanner, ABoundOnCollisionChecksEndsTheSearchTheSameWayEveryTime) {
  CollisionScene scene(shipped_panda(), table_and_wall());
  auto planner = make_plugin<MotionPlanner>("ompl", {{"max_checks", std::int64_t{50}}});
  PlanRequest r;
  r.start = ik_top_down(Vec3(0.45, -0.25, 0.15));
  r.goal = ik_top_down(Vec3(0.45, 0.25, 0.15));
  r.seed = 11;
  auto a = planner->plan(scene, r);
  auto b = planner->plan(scene, r);
  ASSERT_FALSE(a.is_ok());
  ASSERT_FALSE(b.is_ok());
  EXPECT_NE(a.message().find("within 50 collision checks (max_checks)"), std::string::npos) << a.message();
  EXPECT_EQ(a.message(), b.message());
}

TEST(OmplPlanner, CollisionAvoidanceOffGoesStraightThroughTheWall) {
  CollisionScene scene(shipped_panda(), table_and_wall());
  auto planner = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  r.start = ik_top_down(Vec3(0.45, -0.25, 0.15));
  r.goal = ik_top_down(Vec3(0.45, 0.25, 0.15));
  r.avoid_collisions = false;
  auto t = planner->plan(scene, r);
  ASSERT_TRUE(t.is_ok()) << t.message();
  bool hits = false;
  for (const VecX& q : t->positions) hits = hits || !scene.is_valid(q, true);
  EXPECT_TRUE(hits);
}

TEST(OmplPlanner, CartesianLineKeepsTheTcpOnTheLine) {
  CollisionScene scene(shipped_panda(), table_and_wall());
  auto planner = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  const Vec3 a(0.6, -0.3, 0.25), b(0.6, -0.3, 0.08);
  r.start = ik_top_down(a);
  r.goal = ik_top_down(b);
  r.cartesian_line = true;
  auto t = planner->plan(scene, r);
  ASSERT_TRUE(t.is_ok()) << t.message();
  for (const VecX& q : t->positions) {
    const Vec3 p = shipped_panda().ee_pose(q).translation();
    EXPECT_LT(std::hypot(p.x() - 0.6, p.y() + 0.3), 1e-3);
  }
  EXPECT_LT((shipped_panda().ee_pose(t->positions.back()).translation() - b).norm(), 1e-3);
  // Times increase and the motion starts and ends at rest.
  for (size_t i = 1; i < t->times.size(); ++i) EXPECT_GT(t->times[i], t->times[i - 1]);
  EXPECT_LT(t->velocities.back().norm(), 1e-9);
}

TEST(OmplPlanner, BlockedGoalAndUnreachableLineAreErrors) {
  CollisionScene scene(shipped_panda(), table_and_wall());
  auto planner = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  r.start = shipped_panda().spec().home;
  r.goal = ik_top_down(Vec3(0.6, 0.3, 0.0));  // fingers in the table
  auto t = planner->plan(scene, r);
  ASSERT_FALSE(t.is_ok());
  EXPECT_NE(t.message().find("goal configuration is in collision"), std::string::npos) << t.message();
  PlanRequest line;
  line.start = ik_top_down(Vec3(0.6, -0.3, 0.25));
  line.goal = ik_top_down(Vec3(0.6, -0.3, 0.0));
  line.cartesian_line = true;
  auto l = planner->plan(scene, line);
  ASSERT_FALSE(l.is_ok());
  EXPECT_NE(l.message().find("Cartesian line is blocked"), std::string::npos) << l.message();
}

}  // namespace
}  // namespace densereward
