// Every physics backend on real worlds: exact state restore, resting contact, grasp contacts,
// determinism, refusal of what it cannot represent. Each test runs on MuJoCo, Bullet and Simbody.
#include <gtest/gtest.h>

#include <limits>

#include "integration/support/world_fixture.h"

namespace densereward {
namespace {

using testing::pipeline;

class Backend : public ::testing::TestWithParam<std::string> {
 protected:
  PluginPtr<PhysicsBackend> make() { return pipeline().physics(GetParam()); }
};

struct Snapshot {
  RobotState robot;
  std::vector<Pose> links, bodies;
  double time;
};

Snapshot snapshot(const PhysicsBackend& p) {
  Snapshot s;
  s.robot = p.robot_state();
  p.poses(s.links, s.bodies);
  s.time = p.time();
  return s;
}

void expect_bitwise_equal(const Snapshot& a, const Snapshot& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.robot.arm_positions, b.robot.arm_positions);
  EXPECT_EQ(a.robot.arm_velocities, b.robot.arm_velocities);
  EXPECT_EQ(a.robot.gripper_opening, b.robot.gripper_opening);
  ASSERT_EQ(a.bodies.size(), b.bodies.size());
  for (size_t i = 0; i < a.bodies.size(); ++i) EXPECT_EQ(a.bodies[i].matrix(), b.bodies[i].matrix()) << i;
  for (size_t i = 0; i < a.links.size(); ++i) EXPECT_EQ(a.links[i].matrix(), b.links[i].matrix()) << i;
}

// A scripted motion: move joints 1 and 2 and close the gripper.
void drive(PhysicsBackend& p, const VecX& home, int control_steps) {
  for (int k = 0; k < control_steps; ++k) {
    VecX q = home;
    q[0] += 0.3 * std::sin(0.05 * k);
    q[1] += 0.2 * std::sin(0.03 * k);
    p.set_joint_targets(q, VecX::Zero(7));
    p.set_gripper(k > control_steps / 2 ? 0.0 : 0.08, 10.0);
    ASSERT_TRUE(p.step(5).is_ok());
  }
}

TEST_P(Backend, RestoreGivesBitExactReplay) {
  auto& pl = pipeline();
  const WorldSpec world = pl.world(1);
  auto physics = make();
  ASSERT_TRUE(physics->build(world).is_ok());
  drive(*physics, world.robot.home, 20);
  ASSERT_NE(physics->state(), nullptr);
  const auto saved = physics->state()->save();
  drive(*physics, world.robot.home, 60);
  const Snapshot first = snapshot(*physics);
  ASSERT_TRUE(physics->state()->restore(*saved).is_ok());
  drive(*physics, world.robot.home, 60);
  expect_bitwise_equal(first, snapshot(*physics));
}

TEST_P(Backend, SameCommandsSameTrajectory) {
  auto& pl = pipeline();
  const WorldSpec world = pl.world(2);
  auto a = make();
  auto b = make();
  ASSERT_TRUE(a->build(world).is_ok());
  ASSERT_TRUE(b->build(world).is_ok());
  drive(*a, world.robot.home, 50);
  drive(*b, world.robot.home, 50);
  expect_bitwise_equal(snapshot(*a), snapshot(*b));
}

// A NaN command is an error on the very next step (MuJoCo would zero it and carry on with a
// different robot motion), not a silently different episode.
TEST_P(Backend, NonFiniteCommandFailsTheNextStep) {
  auto& pl = pipeline();
  const WorldSpec world = pl.world(3);
  auto physics = make();
  ASSERT_TRUE(physics->build(world).is_ok());
  drive(*physics, world.robot.home, 5);
  VecX q = world.robot.home;
  q[2] = std::numeric_limits<double>::quiet_NaN();
  physics->set_joint_targets(q, VecX::Zero(7));
  const Status st = physics->step(1);
  ASSERT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find("not finite"), std::string::npos) << st.message();
}

TEST_P(Backend, ArmHoldsItsHomePose) {
  auto& pl = pipeline();
  const WorldSpec world = pl.world(3);
  auto physics = make();
  ASSERT_TRUE(physics->build(world).is_ok());
  physics->set_joint_targets(world.robot.home, VecX::Zero(7));
  ASSERT_TRUE(physics->step(500).is_ok());  // 1 s
  const RobotState s = physics->robot_state();
  EXPECT_LT((s.arm_positions - world.robot.home).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_NEAR(s.gripper_opening, 0.08, 1e-3);
}

TEST_P(Backend, DroppedBoxComesToRestOnTheTable) {
  auto& pl = pipeline();
  WorldSpec world = pl.world(4);
  BodySpec box;
  box.name = "dropped_box";
  box.role = BodySpec::Role::kObject;
  box.dynamic = true;
  box.pose = Pose(Eigen::Translation3d(0.75, 0.45, 0.3));
  box.inertial.mass = 0.2;
  box.inertial.inertia = Eigen::Matrix3d::Identity() * 0.2 * (0.05 * 0.05 * 2) / 12;
  Geometry g;
  g.type = Geometry::Type::kBox;
  g.size = Vec3(0.05, 0.05, 0.05);
  box.geoms.push_back(g);
  world.bodies.push_back(box);
  auto physics = make();
  ASSERT_TRUE(physics->build(world).is_ok());
  ASSERT_TRUE(physics->step(750).is_ok());  // 1.5 s
  const Pose before = *physics->body_pose("dropped_box");
  ASSERT_TRUE(physics->step(100).is_ok());
  const Pose after = *physics->body_pose("dropped_box");
  EXPECT_NEAR(after.translation().z(), 0.025, 2e-3);
  EXPECT_LT((after.translation() - before.translation()).norm(), 1e-4);  // at rest
  bool on_table = false;
  for (const Contact& c : physics->contacts())
    on_table = on_table || (c.body_a == "table" && c.body_b == "dropped_box") ||
               (c.body_a == "dropped_box" && c.body_b == "table");
  EXPECT_TRUE(on_table);
}

TEST_P(Backend, ClosingFingersOnAnObjectReportsGripperContact) {
  auto& pl = pipeline();
  WorldSpec world = pl.world(5);
  // Replace the sampled target by a 5 cm box at a known place.
  const int obj = testing::body_index(world, "object");
  ASSERT_GE(obj, 0);
  BodySpec& box = world.bodies[static_cast<size_t>(obj)];
  box.pose = Pose(Eigen::Translation3d(0.5, 0.0, 0.025));
  box.geoms.clear();
  Geometry g;
  g.type = Geometry::Type::kBox;
  g.size = Vec3(0.05, 0.05, 0.05);
  box.geoms.push_back(g);
  box.inertial.mass = 0.2;
  box.inertial.com = Vec3::Zero();
  box.inertial.inertia = Eigen::Matrix3d::Identity() * 8.3e-5;
  // Move the container out of the way.
  world.bodies[static_cast<size_t>(testing::body_index(world, "container"))].pose =
      Pose(Eigen::Translation3d(0.5, 0.45, 0.005));

  Pose grasp = Pose::Identity();
  grasp.translation() = Vec3(0.5, 0.0, 0.025);
  grasp.linear() = Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  const auto ik = pl.factory.kinematics().solve_ik(grasp, world.robot.home);
  ASSERT_TRUE(ik.ok) << ik.reason;

  auto physics = make();
  ASSERT_TRUE(physics->build(world).is_ok());
  ASSERT_TRUE(physics->set_robot_configuration(ik.q, 0.08).is_ok());
  physics->set_joint_targets(ik.q, VecX::Zero(7));
  ASSERT_TRUE(physics->step(50).is_ok());
  auto touching = [&](const std::string& link) {
    for (const Contact& c : physics->contacts())
      if ((c.body_a == link && c.body_b == "object") || (c.body_b == link && c.body_a == "object"))
        return true;
    return false;
  };
  EXPECT_FALSE(touching("panda_finger1"));
  physics->set_gripper(0.0, 10.0);
  ASSERT_TRUE(physics->step(300).is_ok());
  EXPECT_TRUE(touching("panda_finger1"));
  EXPECT_TRUE(touching("panda_finger2"));
  EXPECT_NEAR(physics->robot_state().gripper_opening, 0.05, 3e-3);
}

TEST_P(Backend, RefusesJointsItCannotRepresent) {
  auto& pl = pipeline();
  WorldSpec world = pl.world(1);
  world.robot.joints.back().type = JointSpec::Type::kPlanar;
  const std::string name = world.robot.joints.back().name;
  auto physics = make();
  const Status s = physics->build(world);
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find(GetParam() + ": joint '" + name + "'"), std::string::npos) << s.message();
}

INSTANTIATE_TEST_SUITE_P(Engines, Backend, ::testing::Values("mujoco", "bullet", "simbody"),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
}  // namespace densereward
