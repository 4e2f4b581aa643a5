// The arm session (core/episode/arm_session.h) on MuJoCo with the default pipeline: a settled start,
// what an action does (written once for episodes, MPC and RL), and a save/restore that replays.
#include "core/episode/arm_session.h"

#include <gtest/gtest.h>

#include "integration/support/world_fixture.h"

namespace densereward {
namespace {

using testing::DefaultPipeline;

TEST(ArmSession, StartsSettledAtHomeWithTheHandOpenAndTheTrackerInReach) {
  DefaultPipeline p;
  auto physics = p.physics();
  const EpisodeOptions eo;
  ArmSession s(p.factory, eo, *physics);
  s.start(3);
  EXPECT_NEAR(s.time(), eo.settle_time, 1e-9);
  EXPECT_EQ(s.target(), p.factory.robot().home);
  EXPECT_EQ(s.opening(), p.factory.kinematics().max_opening());
  EXPECT_EQ(s.tracker().phase(), Phase::kReach);
  EXPECT_EQ(s.tracker().progress(), 0.0);
  EXPECT_EQ(s.reading().object.translation(), s.rest_pose().translation());
  EXPECT_FALSE(s.scene().instruction.empty());
  EXPECT_EQ(s.steps_per_frame(), 5) << "20 Hz frames of 100 Hz control steps";
}

TEST(ArmSession, ATranslationMovesTheTcpAndOneOutOfReachLeavesTheArmWhereItIs) {
  DefaultPipeline p;
  auto physics = p.physics();
  const EpisodeOptions eo;
  ArmSession s(p.factory, eo, *physics);
  s.start(3);
  const Vec3 before = s.reading().ee.translation();
  const ArmMotion away = s.motion(ArmAction{Vec3(5.0, 0, 0), false, 0.4});
  EXPECT_EQ(away.goal, away.from) << "5 m away is out of reach: the arm stays";
  EXPECT_EQ(away.steps, 40);
  const ArmMotion down = s.motion(ArmAction{Vec3(0, 0, -0.05), false, 0.4});
  EXPECT_NE(down.goal, down.from);
  EXPECT_FALSE(down.release);
  int steps = 0;
  s.run(down, [](const char*, const std::string&) {}, [&](int) { ++steps; });
  EXPECT_EQ(steps, 40);
  EXPECT_EQ(s.target(), down.goal);
  EXPECT_NEAR((s.reading().ee.translation() - before).z(), -0.05, 0.01);
  EXPECT_NEAR((s.reading().ee.translation() - before).head<2>().norm(), 0.0, 0.01);
}

TEST(ArmSession, AToggleClosesAnOpenHandAndOpensAClosedOneWithoutMovingTheArm) {
  DefaultPipeline p;
  auto physics = p.physics();
  const EpisodeOptions eo;
  ArmSession s(p.factory, eo, *physics);
  s.start(3);
  const ArmMotion close = s.motion(ArmAction{Vec3::Zero(), true, 0.4});
  EXPECT_EQ(close.opening, 0.0);
  EXPECT_EQ(close.goal, close.from);
  s.run(close, [](const char*, const std::string&) {});
  EXPECT_LT(s.reading().robot.gripper_opening, 0.01);
  const ArmMotion open = s.motion(ArmAction{Vec3::Zero(), true, 0.4});
  EXPECT_EQ(open.opening, p.factory.kinematics().max_opening());
  EXPECT_FALSE(open.release) << "opening the hand before any lift is no release";
  // The RL environment's form: the gripper commanded closed or open, with a translation.
  const ArmMotion rl = s.motion(Vec3(0, 0.02, 0), true, 0.2);
  EXPECT_EQ(rl.opening, 0.0);
  EXPECT_EQ(rl.steps, 20);
}

TEST(ArmSession, ARestoredStateReplaysBitForBitOnItsOwnAndOnAJoinedBackend) {
  DefaultPipeline p;
  auto physics = p.physics(), other = p.physics();
  const EpisodeOptions eo;
  ArmSession s(p.factory, eo, *physics), lane(p.factory, eo, *other);
  s.start(5);
  lane.join(s);
  const ArmSession::Snapshot saved = s.save();
  const ArmAction act{Vec3(0.05, -0.05, -0.05), false, 0.4};
  auto roll = [&](ArmSession& session) {
    session.restore(saved);
    session.run(session.motion(act), [](const char*, const std::string&) {});
    return std::make_tuple(session.reading().robot.arm_positions, session.reading().object.translation(), session.time(),
                           session.tracker().progress());
  };
  const auto first = roll(s), again = roll(s), joined = roll(lane);
  EXPECT_EQ(first, again);
  EXPECT_EQ(first, joined);
  EXPECT_GT(std::get<3>(first), 0.0) << "closer to the object: Reach progress";
}

}  // namespace
}  // namespace densereward
