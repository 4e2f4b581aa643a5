// The mountain curve (plugins/curves/mountain): peaks at the failure, then halves per half-life.
#include <gtest/gtest.h>

#include <cmath>

#include "unit/support/plugin_test_util.h"
#include "densereward/reward_curve.h"

namespace densereward {
namespace {

using testing::make_plugin;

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
