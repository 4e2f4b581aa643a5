// The statistics the reports share (core/common/statistics.h): correlations with ties averaged,
// nothing measured over constants or single values, and a mean's sd and standard error.
#include "core/common/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace densereward {
namespace {

TEST(Metrics, HandComputed) {
  EXPECT_NEAR(pearson({1, 2, 3}, {2, 4, 6}), 1.0, 1e-12);
  EXPECT_NEAR(pearson({1, 2, 3}, {3, 2, 1}), -1.0, 1e-12);
  EXPECT_NEAR(spearman({1, 3, 2}, {1, 2, 3}), 0.5, 1e-12);
  EXPECT_NEAR(value_order_correlation({0, 0.5, 0.5, 1}), 4.5 / std::sqrt(22.5), 1e-12);
  // Over a constant or fewer than two values a correlation is not measured ("n/a"), not zero.
  EXPECT_TRUE(std::isnan(value_order_correlation({0.3, 0.3, 0.3})));
  EXPECT_TRUE(std::isnan(pearson({1, 2, 3}, {0.5, 0.5, 0.5})));
  EXPECT_TRUE(std::isnan(pearson({1}, {2})));
  EXPECT_NEAR(value_order_correlation({0.1, 0.2, 0.9}), 1.0, 1e-12);
}

TEST(Metrics, MeanSpreadNamesSdAndSe) {
  const MeanSpread m = mean_spread({1, 2, 3, 4});
  EXPECT_EQ(m.n, 4u);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.sd, std::sqrt(5.0 / 3.0), 1e-12);  // the sample sd (n - 1)
  EXPECT_NEAR(m.se, m.sd / 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(mean_spread({}).mean)) << "a mean over nothing is not measured";
  const MeanSpread one = mean_spread({0.7});
  EXPECT_DOUBLE_EQ(one.mean, 0.7);
  EXPECT_TRUE(std::isnan(one.sd) && std::isnan(one.se)) << "no spread over one value";
  EXPECT_EQ(metric_text(one.sd), "n/a");
  EXPECT_EQ(metric_text(0.12345), "0.123");
}

}  // namespace
}  // namespace densereward
