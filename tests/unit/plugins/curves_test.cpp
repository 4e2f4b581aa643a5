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
