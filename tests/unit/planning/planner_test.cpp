// CollisionScene and the OMPL planner plugin: collision verdicts, collision-free paths checked
// densely, limits respected, determinism (the search bounded by collision checks), planning
// through obstacles when asked, straight lines.
#include <gtest/gtest.h>

#include "core/planning/collision_scene.h"
#include "core/robot/robot_loader.h"
#include "../plugins/plugin_test_util.h"

namespace densereward {
namespace {

using testing::make_plugin;

const RobotKinematics& panda() {
  static const RobotKinematics k = [] {
    RobotOptions o;
    o.urdf = std::string(DR_SOURCE_DIR) + "/configs/robots/panda.urdf";
    o.ee_link = "panda_tcp";
    o.finger_joints = {"panda_finger_joint1"};
    o.home = {0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4};
    return RobotKinematics(load_robot(o));
  }();
  return k;
}

BodySpec box(const std::string& name, const Vec3& centre, const Vec3& size) {
  BodySpec b;
  b.name = name;
  b.pose = Pose(Eigen::Translation3d(centre));
  Geometry g;
  g.type = Geometry::Type::kBox;
  g.size = size;
  b.geoms.push_back(g);
  return b;
}

std::vector<BodySpec> table_with_wall() {
  return {box("table", Vec3(0.45, 0, -0.02), Vec3(1.0, 1.2, 0.04)),
          box("wall", Vec3(0.45, 0.0, 0.25), Vec3(0.1, 0.04, 0.5))};
}

Pose top_down(const Vec3& p) {
  Pose t = Pose::Identity();
  t.translation() = p;
  t.linear() = Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  return t;
}

VecX ik(const Vec3& p) {
  const auto r = panda().solve_ik(top_down(p), panda().spec().home);
  EXPECT_TRUE(r.ok) << r.reason;
  return r.q;
}

TEST(CollisionScene, HomeIsFreeAndAHandInTheTableIsNot) {
  CollisionScene scene(panda(), table_with_wall());
  EXPECT_TRUE(scene.is_valid(panda().spec().home, true));
  const VecX low = ik(Vec3(0.6, 0.3, 0.0));  // TCP at the table surface: fingertips inside it
  EXPECT_FALSE(scene.is_valid(low, true));
  EXPECT_NE(scene.first_collision(low).find("table"), std::string::npos) << scene.first_collision(low);
  EXPECT_TRUE(scene.is_valid(low, false));  // collisions off: only limits
  VecX out = panda().spec().home;
  out[0] = 3.5;
  EXPECT_FALSE(scene.is_valid(out, false));
}

TEST(CollisionScene, IgnoredAndAttachedBodies) {
  std::vector<BodySpec> bodies = table_with_wall();
  bodies.push_back(box("object", Vec3(0.5, -0.3, 0.025), Vec3(0.05, 0.05, 0.05)));
  CollisionScene scene(panda(), bodies);
  const VecX grasp = ik(Vec3(0.5, -0.3, 0.025));
  scene.set_gripper_opening(0.05);
  EXPECT_NE(scene.first_collision(grasp).find("object"), std::string::npos);
  scene.set_ignored({"object"});
  EXPECT_EQ(scene.first_collision(grasp), "");
  // Carried: the object follows the hand and now hits the wall when the hand is beside it.
  scene.set_ignored({});
  scene.attach("object", grasp);
  EXPECT_EQ(scene.first_collision(grasp), "");  // touching the table it stood on is allowed
  const VecX at_wall = ik(Vec3(0.45, 0.06, 0.2));
  EXPECT_NE(scene.first_collision(at_wall), "");
}

struct Planned {
  CollisionScene scene;
  PlanRequest request;
};

TEST(OmplPlanner, PathAroundAWallIsCollisionFreeWhenCheckedDensely) {
  CollisionScene scene(panda(), table_with_wall());
  auto planner = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  r.start = ik(Vec3(0.45, -0.25, 0.15));
  r.goal = ik(Vec3(0.45, 0.25, 0.15));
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
  CollisionScene scene(panda(), table_with_wall());
  auto p1 = make_plugin<MotionPlanner>("ompl");
  auto p2 = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  r.start = ik(Vec3(0.45, -0.25, 0.15));
  r.goal = ik(Vec3(0.45, 0.25, 0.15));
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
  CollisionScene scene(panda(), table_with_wall());
  auto planner = make_plugin<MotionPlanner>("ompl", {{"max_checks", std::int64_t{50}}});
  PlanRequest r;
  r.start = ik(Vec3(0.45, -0.25, 0.15));
  r.goal = ik(Vec3(0.45, 0.25, 0.15));
  r.seed = 11;
  auto a = planner->plan(scene, r);
  auto b = planner->plan(scene, r);
  ASSERT_FALSE(a.is_ok());
  ASSERT_FALSE(b.is_ok());
  EXPECT_NE(a.message().find("within 50 collision checks (max_checks)"), std::string::npos) << a.message();
  EXPECT_EQ(a.message(), b.message());
}

TEST(OmplPlanner, CollisionAvoidanceOffGoesStraightThroughTheWall) {
  CollisionScene scene(panda(), table_with_wall());
  auto planner = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  r.start = ik(Vec3(0.45, -0.25, 0.15));
  r.goal = ik(Vec3(0.45, 0.25, 0.15));
  r.avoid_collisions = false;
  auto t = planner->plan(scene, r);
  ASSERT_TRUE(t.is_ok()) << t.message();
  bool hits = false;
  for (const VecX& q : t->positions) hits = hits || !scene.is_valid(q, true);
  EXPECT_TRUE(hits);
}

TEST(OmplPlanner, CartesianLineKeepsTheTcpOnTheLine) {
  CollisionScene scene(panda(), table_with_wall());
  auto planner = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  const Vec3 a(0.6, -0.3, 0.25), b(0.6, -0.3, 0.08);
  r.start = ik(a);
  r.goal = ik(b);
  r.cartesian_line = true;
  auto t = planner->plan(scene, r);
  ASSERT_TRUE(t.is_ok()) << t.message();
  for (const VecX& q : t->positions) {
    const Vec3 p = panda().ee_pose(q).translation();
    EXPECT_LT(std::hypot(p.x() - 0.6, p.y() + 0.3), 1e-3);
  }
  EXPECT_LT((panda().ee_pose(t->positions.back()).translation() - b).norm(), 1e-3);
  // Times increase and the motion starts and ends at rest.
  for (size_t i = 1; i < t->times.size(); ++i) EXPECT_GT(t->times[i], t->times[i - 1]);
  EXPECT_LT(t->velocities.back().norm(), 1e-9);
}

TEST(OmplPlanner, BlockedGoalAndUnreachableLineAreErrors) {
  CollisionScene scene(panda(), table_with_wall());
  auto planner = make_plugin<MotionPlanner>("ompl");
  PlanRequest r;
  r.start = panda().spec().home;
  r.goal = ik(Vec3(0.6, 0.3, 0.0));  // fingers in the table
  auto t = planner->plan(scene, r);
  ASSERT_FALSE(t.is_ok());
  EXPECT_NE(t.message().find("goal configuration is in collision"), std::string::npos) << t.message();
  PlanRequest line;
  line.start = ik(Vec3(0.6, -0.3, 0.25));
  line.goal = ik(Vec3(0.6, -0.3, 0.0));
  line.cartesian_line = true;
  auto l = planner->plan(scene, line);
  ASSERT_FALSE(l.is_ok());
  EXPECT_NE(l.message().find("Cartesian line is blocked"), std::string::npos) << l.message();
}

}  // namespace
}  // namespace densereward
