// Reward curves: the shapes at the events that define them.
#include <gtest/gtest.h>

#include <cmath>

#include "densereward/reward_curve.h"
#include "plugin_test_util.h"

namespace densereward {
namespace {

using testing::make_plugin;

// Progress that rises, dips (an object settling) and rises again.
std::vector<double> bumpy_progress(int n) {
  std::vector<double> p(n);
  for (int t = 0; t < n; ++t) p[t] = 0.9 * t / (n - 1) - (t == n / 2 ? 0.2 : 0.0);
  return p;
}

TEST(MonotonicCurve, NeverFallsAndEndsAtOneWhenCompleted) {
  auto curve = make_plugin<RewardCurve>("monotonic");
  const auto progress = bumpy_progress(41);
  EventLog events;
  CurveInput in;
  in.progress = progress;
  in.events = &events;
  in.task_completed = true;
  auto out = curve->label(in);
  ASSERT_TRUE(out.is_ok()) << out.message();
  ASSERT_EQ(out->size(), progress.size());
  for (size_t t = 1; t < out->size(); ++t) EXPECT_GE((*out)[t], (*out)[t - 1]) << t;
  EXPECT_DOUBLE_EQ(out->back(), 1.0);
  EXPECT_DOUBLE_EQ(out->front(), 0.0);
}

TEST(MonotonicCurve, IncompleteTaskDoesNotReachOne) {
  auto curve = make_plugin<RewardCurve>("monotonic");
  const auto progress = bumpy_progress(41);
  CurveInput in;
  in.progress = progress;
  in.task_completed = false;
  auto out = curve->label(in);
  ASSERT_TRUE(out.is_ok());
  EXPECT_NEAR(out->back(), 0.9, 1e-12);
}

TEST(MonotonicCurve, ExponentShapesProgress) {
  auto curve = make_plugin<RewardCurve>("monotonic", {{"exponent", 2.0}});
  const std::vector<double> progress{0.0, 0.5, 1.0};
  CurveInput in;
  in.progress = progress;
  auto out = curve->label(in);
  ASSERT_TRUE(out.is_ok());
  EXPECT_DOUBLE_EQ((*out)[1], 0.25);
}

TEST(MountainCurve, PeaksAtTheFailureFrameThenHalvesPerHalfLife) {
  auto curve = make_plugin<RewardCurve>("mountain", {{"half_life", 0.5}, {"floor", 0.1}});
  std::vector<double> progress(60);
  for (int t = 0; t < 60; ++t) progress[t] = std::min(1.0, t / 40.0);
  CurveInput in;
  in.progress = progress;
  in.frame_dt = 0.05;
  in.anchors["failure"] = 30;
  auto out = curve->label(in);
  ASSERT_TRUE(out.is_ok()) << out.message();
  const auto& r = *out;
  const auto peak = std::max_element(r.begin(), r.end()) - r.begin();
  EXPECT_EQ(peak, 30);
  EXPECT_DOUBLE_EQ(r[30], 0.75);
  // 0.5 s = 10 frames later it is halfway between peak and floor.
  EXPECT_NEAR(r[40], 0.1 + (0.75 - 0.1) / 2, 1e-12);
  for (int t = 31; t < 60; ++t) EXPECT_LT(r[t], r[t - 1]);
  for (int t = 1; t <= 30; ++t) EXPECT_GE(r[t], r[t - 1]);
  EXPECT_LT(r.back(), 1.0);
}

TEST(MountainCurve, PeakIsCappedBelowCompletion) {
  auto curve = make_plugin<RewardCurve>("mountain");
  const std::vector<double> progress{0.2, 1.0, 1.0, 1.0};
  CurveInput in;
  in.progress = progress;
  in.anchors["failure"] = 2;
  auto out = curve->label(in);
  ASSERT_TRUE(out.is_ok());
  EXPECT_DOUBLE_EQ((*out)[2], 0.95);
}

TEST(MountainCurve, MissingAnchorIsAnError) {
  auto curve = make_plugin<RewardCurve>("mountain");
  const std::vector<double> progress{0.1, 0.2};
  CurveInput in;
  in.progress = progress;
  auto out = curve->label(in);
  ASSERT_FALSE(out.is_ok());
  EXPECT_NE(out.message().find("anchor 'failure'"), std::string::npos);
}

TEST(MountainCurve, FloorAboveCapRejectedAtCreation) {
  EXPECT_THROW(make_plugin<RewardCurve>("mountain", {{"floor", 0.99}}), PluginLoadError);
}

}  // namespace
}  // namespace densereward

namespace densereward {
namespace {

TEST(ScaledCurve, IsTheSuccessCurveTimesTheModesScale) {
  auto curve = testing::make_plugin<RewardCurve>("scaled");
  const std::vector<double> progress{0.0, 0.3, 0.2, 0.8, 1.0};
  CurveInput in;
  in.progress = progress;
  in.task_completed = true;
  in.values["scale"] = 0.7;
  auto out = curve->label(in);
  ASSERT_TRUE(out.is_ok());
  const std::vector<double> expect{0.0, 0.21, 0.21, 0.56, 0.7};
  for (size_t i = 0; i < expect.size(); ++i) EXPECT_NEAR((*out)[i], expect[i], 1e-12) << i;
  in.values.clear();  // no scale from the mode: the curve's own factor (0.8)
  EXPECT_NEAR(curve->label(in)->back(), 0.8, 1e-12);
}

TEST(DipRecoverCurve, DropsInsideTheCollisionThenClimbsToThePenalisedEnd) {
  auto curve = testing::make_plugin<RewardCurve>("dip_recover", {{"dip_depth", 0.5}, {"penalty", 0.2}});
  std::vector<double> progress;
  for (int t = 0; t <= 20; ++t) progress.push_back(t / 20.0 * 0.3);  // approach
  for (int t = 0; t <= 10; ++t) progress.push_back(0.3);              // colliding
  for (int t = 1; t <= 30; ++t) progress.push_back(0.3 + 0.7 * t / 30.0);
  CurveInput in;
  in.progress = progress;
  in.anchors = {{"dip_start", 20}, {"dip_end", 30}};
  in.task_completed = true;
  auto out = curve->label(in);
  ASSERT_TRUE(out.is_ok()) << out.message();
  const auto& r = *out;
  EXPECT_NEAR(r[20], 0.3, 1e-12);  // unperturbed before the collision
  for (int t = 21; t <= 30; ++t) EXPECT_LT(r[static_cast<size_t>(t)], r[static_cast<size_t>(t - 1)]) << t;
  EXPECT_NEAR(r[30], 0.15, 1e-12);  // half lost by the end of the collision
  for (size_t t = 31; t < r.size(); ++t) EXPECT_GE(r[t], r[t - 1]) << t;
  EXPECT_NEAR(r.back(), 0.8, 1e-12);  // 1 - penalty
  in.anchors.erase("dip_end");
  EXPECT_FALSE(curve->label(in).is_ok());
}

}  // namespace
}  // namespace densereward
