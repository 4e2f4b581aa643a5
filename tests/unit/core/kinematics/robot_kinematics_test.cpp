// Kinematics of the default arm: FK against hand-computed poses, Jacobian against finite
// differences, IK round trips and a clear failure on an unreachable pose.
#include "core/kinematics/robot_kinematics.h"

#include <gtest/gtest.h>

#include <random>

#include "core/robot/robot_loader.h"

namespace densereward {
namespace {

RobotSpec panda() {
  RobotOptions o;
  o.urdf = std::string(DR_SOURCE_DIR) + "/configs/robots/panda.urdf";
  o.ee_link = "panda_tcp";
  o.finger_joints = {"panda_finger_joint1"};
  o.home = {0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4};
  return load_robot(o);
}

TEST(RobotKinematics, ZeroPoseMatchesTheDhTable) {
  RobotKinematics k(panda());
  // q = 0: the arm stands straight up; x = a4 + a5 + a7 = 0.0825 - 0.0825 + 0.088, z = d1 + d3 +
  // d5 - flange - tcp, pointing down.
  const Pose p = k.ee_pose(VecX::Zero(7));
  EXPECT_NEAR(p.translation().x(), 0.088, 1e-9);
  EXPECT_NEAR(p.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(p.translation().z(), 0.333 + 0.316 + 0.384 - 0.107 - 0.1034, 1e-9);
  EXPECT_NEAR(p.linear()(2, 2), -1.0, 1e-9);  // approach axis points down
}

TEST(RobotKinematics, ReadyPoseMatchesHandComputation) {
  const RobotSpec spec = panda();
  RobotKinematics k(spec);
  const Pose p = k.ee_pose(spec.home);
  // The maker's ready pose puts the flange at (0.3069, 0, 0.5903) with the hand aligned to the
  // world axes and pointing down; the TCP is 0.1034 m further down.
  EXPECT_NEAR(p.translation().x(), 0.30689, 1e-4);
  EXPECT_NEAR(p.translation().y(), 0.0, 1e-4);
  EXPECT_NEAR(p.translation().z(), 0.59028 - 0.1034, 1e-4);
  EXPECT_TRUE(p.linear().isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), 1e-4))
      << p.linear();
}

TEST(RobotKinematics, FingersOpenSymmetrically) {
  const RobotSpec spec = panda();
  RobotKinematics k(spec);
  EXPECT_NEAR(k.max_opening(), 0.08, 1e-12);
  const auto poses = k.link_poses(spec.home, k.finger_position(0.06));
  Vec3 f1 = Vec3::Zero(), f2 = Vec3::Zero(), hand = Vec3::Zero();
  for (size_t i = 0; i < spec.links.size(); ++i) {
    if (spec.links[i].name == "panda_finger1") f1 = poses[i].translation();
    if (spec.links[i].name == "panda_finger2") f2 = poses[i].translation();
    if (spec.links[i].name == "panda_hand") hand = poses[i].translation();
  }
  EXPECT_NEAR((f1 - f2).norm(), 0.06, 1e-9);
  EXPECT_NEAR(((f1 + f2) / 2 - hand).norm(), 0.0584, 1e-9);
}

TEST(RobotKinematics, JacobianMatchesFiniteDifferences) {
  const RobotSpec spec = panda();
  RobotKinematics k(spec);
  VecX q = spec.home;
  q[0] += 0.3;
  q[2] -= 0.2;
  const Eigen::MatrixXd J = k.jacobian(q);
  const double h = 1e-6;
  for (int i = 0; i < 7; ++i) {
    VecX qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const Vec3 dp = (k.ee_pose(qp).translation() - k.ee_pose(qm).translation()) / (2 * h);
    EXPECT_LT((dp - J.block<3, 1>(0, i)).norm(), 1e-6) << i;
    const Eigen::AngleAxisd dr(k.ee_pose(qp).linear() * k.ee_pose(qm).linear().transpose());
    EXPECT_LT((dr.axis() * dr.angle() / (2 * h) - J.block<3, 1>(3, i)).norm(), 1e-6) << i;
  }
}

TEST(RobotKinematics, IkRoundTripsWithinAMillimetre) {
  const RobotSpec spec = panda();
  RobotKinematics k(spec);
  std::mt19937_64 rng(42);
  int solved = 0;
  const int n = 40;
  for (int trial = 0; trial < n; ++trial) {
    VecX q(7);
    for (int i = 0; i < 7; ++i) {
      const double lo = k.lower_limits()[i], hi = k.upper_limits()[i], margin = 0.1 * (hi - lo);
      q[i] = std::uniform_real_distribution<double>(lo + margin, hi - margin)(rng);
    }
    const Pose target = k.ee_pose(q);
    const auto r = k.solve_ik(target, spec.home);
    if (!r.ok) continue;
    ++solved;
    const Pose reached = k.ee_pose(r.q);
    EXPECT_LT((reached.translation() - target.translation()).norm(), 1e-3);
    EXPECT_LT(Eigen::AngleAxisd(reached.linear() * target.linear().transpose()).angle(), 0.01);
    for (int i = 0; i < 7; ++i) {
      EXPECT_GE(r.q[i], k.lower_limits()[i]);
      EXPECT_LE(r.q[i], k.upper_limits()[i]);
    }
  }
  EXPECT_EQ(solved, n);
}

TEST(RobotKinematics, IkIsDeterministic) {
  const RobotSpec spec = panda();
  RobotKinematics k(spec);
  Pose target = k.ee_pose(spec.home);
  target.translation() += Vec3(0.15, 0.2, -0.25);
  const auto a = k.solve_ik(target, spec.home), b = k.solve_ik(target, spec.home);
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_EQ(a.q, b.q);
}

TEST(RobotKinematics, UnreachablePoseFailsWithReason) {
  const RobotSpec spec = panda();
  RobotKinematics k(spec);
  Pose target = k.ee_pose(spec.home);
  target.translation() = Vec3(1.5, 0, 0.3);
  const auto r = k.solve_ik(target, spec.home);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("no joint-limited solution"), std::string::npos) << r.reason;
  EXPECT_GT(r.position_error, 0.3);
}

}  // namespace
}  // namespace densereward
