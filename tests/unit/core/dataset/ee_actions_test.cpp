// End-effector delta actions in robomimic's convention from a recorded motion: scaling, the
// world-frame rotation vector, clipping, the gripper's sign and the motionless last frame.
#include "core/dataset/ee_actions.h"

#include <gtest/gtest.h>

#include <cmath>

namespace densereward {
namespace {

FrameRecord frame(const Vec3& p, double yaw, double gripper_command) {
  FrameRecord f;
  f.ee_pose = Pose::Identity();
  f.ee_pose.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  f.ee_pose.translation() = p;
  f.action = VecX::Zero(8);
  f.action[7] = gripper_command;
  return f;
}

TEST(EeActions, AreTheMotionToTheNextFrameScaledAndClipped) {
  const double open = 0.08;
  // 1 cm along x and 0.1 rad about z per frame, then a 10 cm jump, the gripper closing at frame 2.
  std::vector<FrameRecord> frames = {frame({0.40, 0, 0.3}, 0.0, open), frame({0.41, 0, 0.3}, 0.1, open),
                                     frame({0.42, 0, 0.3}, 0.2, 0.0), frame({0.42, 0, 0.4}, 0.2, 0.0)};
  const EeActions a = ee_delta_actions(frames);
  ASSERT_EQ(a.values.size(), 4u * 7);
  auto at = [&](int t, int i) { return a.values[static_cast<size_t>(t * 7 + i)]; };
  EXPECT_NEAR(at(0, 0), 0.01 / kPositionScale, 1e-5);  // 0.2
  EXPECT_NEAR(at(0, 5), 0.1 / kRotationScale, 1e-5);   // the rotation vector's z: 0.2
  EXPECT_NEAR(at(0, 3), 0.0, 1e-6);
  EXPECT_NEAR(at(1, 5), 0.1 / kRotationScale, 1e-5);
  EXPECT_FLOAT_EQ(at(2, 2), 1.0f);  // 10 cm in one frame: clipped to 1
  EXPECT_EQ(a.clipped_frames, 1);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(at(3, i), 0.0f) << i;  // no next frame, no motion
  // -1 open, +1 closed, from the command relative to the widest command of the episode.
  EXPECT_EQ(at(0, 6), -1.0f);
  EXPECT_EQ(at(1, 6), -1.0f);
  EXPECT_EQ(at(2, 6), 1.0f);
  EXPECT_EQ(at(3, 6), 1.0f);
}

TEST(EeActions, RotateInTheWorldFrame) {
  // The hand pitched 90 degrees: a further turn about the world's z is the vector's z, not the hand's.
  FrameRecord a = frame({0, 0, 0}, 0, 0.08), b = frame({0, 0, 0}, 0, 0.08);
  const Eigen::Matrix3d pitch = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  a.ee_pose.linear() = pitch;
  b.ee_pose.linear() = Eigen::AngleAxisd(0.2, Vec3::UnitZ()).toRotationMatrix() * pitch;
  const EeActions e = ee_delta_actions({a, b});
  EXPECT_NEAR(e.values[3], 0.0, 1e-6);
  EXPECT_NEAR(e.values[4], 0.0, 1e-6);
  EXPECT_NEAR(e.values[5], 0.2 / kRotationScale, 1e-6);
}

}  // namespace
}  // namespace densereward
