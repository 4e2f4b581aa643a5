// The dip-and-recover curve (plugins/curves/dip_recover): falls in the collision, climbs to a penalised end.
#include <gtest/gtest.h>

#include <cmath>

#include "unit/support/plugin_test_util.h"
#include "densereward/reward_curve.h"

namespace densereward {
namespace {

using testing::make_plugin;

TEST(DipRecoverCurve, DropsInsideTheCollisionThenClimbsToThePenalisedEnd) {
  auto curve = make_plugin<RewardCurve>("dip_recover", {{"dip_depth", 0.5}, {"penalty", 0.2}});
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
