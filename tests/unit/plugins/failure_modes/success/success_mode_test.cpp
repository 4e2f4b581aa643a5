// The success mode's validity check on hand-made episode records.
#include <gtest/gtest.h>

#include "densereward/failure_mode.h"
#include "unit/support/plugin_test_util.h"

namespace densereward {
namespace {

using testing::make_plugin;

// Object starts at the origin on the table, is touched at frame 2, lifted to `lift` and carried
// to `end_xy`; the container sits at (0.3, 0).
EpisodeRecord record(double lift, double end_x, bool touched = true) {
  EpisodeRecord r;
  r.object_initial_pose = Pose::Identity();
  r.container_pose = Pose(Eigen::Translation3d(0.3, 0, 0));
  for (int t = 0; t < 10; ++t) {
    FrameRecord f;
    const double s = t / 9.0;
    f.object_pose = Pose(Eigen::Translation3d(s * end_x, 0, t >= 3 && t <= 7 ? lift : 0.0));
    r.frames.push_back(f);
  }
  if (touched) r.events.add({events::kContact, 2, 0.1, ""});
  return r;
}

TEST(SuccessMode, AcceptsALiftedAndPlacedObject) {
  auto mode = make_plugin<FailureMode>("success");
  const Verdict v = mode->validate(record(0.10, 0.3));
  EXPECT_TRUE(v.accepted) << v.reason;
  EXPECT_EQ(mode->curve(record(0.1, 0.3)).curve, "monotonic");
}

TEST(SuccessMode, RejectsWithReasons) {
  auto mode = make_plugin<FailureMode>("success");
  EXPECT_EQ(mode->validate(record(0.02, 0.3)).reason, "object not lifted");
  EXPECT_EQ(mode->validate(record(0.10, 0.1)).reason, "object not in container");
  EXPECT_EQ(mode->validate(record(0.10, 0.3, false)).reason, "no gripper-object contact");
  EXPECT_EQ(mode->validate(EpisodeRecord{}).reason, "empty episode");
}

TEST(SuccessMode, ThresholdsAreParameters) {
  auto lenient = make_plugin<FailureMode>("success", {{"min_lift_height", 0.01}});
  EXPECT_TRUE(lenient->validate(record(0.02, 0.3)).accepted);
}

}  // namespace
}  // namespace densereward
