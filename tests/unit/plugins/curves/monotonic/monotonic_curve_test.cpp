// The monotonic curve (plugins/curves/monotonic): never falls, ends at 1 when the task completed.
#include <gtest/gtest.h>

#include <cmath>

#include "unit/support/plugin_test_util.h"
#include "densereward/reward_curve.h"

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

}  // namespace
}  // namespace densereward
