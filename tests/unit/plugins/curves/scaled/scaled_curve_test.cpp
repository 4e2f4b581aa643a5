// The scaled curve (plugins/curves/scaled): the success curve times the mode's scale.
#include <gtest/gtest.h>

#include <cmath>

#include "unit/support/plugin_test_util.h"
#include "densereward/reward_curve.h"

namespace densereward {
namespace {

using testing::make_plugin;

TEST(ScaledCurve, IsTheSuccessCurveTimesTheModesScale) {
  auto curve = make_plugin<RewardCurve>("scaled");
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

}  // namespace
}  // namespace densereward
