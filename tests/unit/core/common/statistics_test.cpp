// The statistics the reports share (core/common/statistics.h): correlations with ties averaged,
// nothing measured over constants or single values, and a mean's sd and standard error.
#include "core/common/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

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

// The mean of 50 zeros and 50 ones: a resample's mean is a Binomial(100, 1/2) count over 100, whose
// 2.5% and 97.5% quantiles are 40 and 60, so the 95% percentile interval is [0.40, 0.60] up to
// the resampling's own noise (about 0.005 at 20,000 resamples).
TEST(Bootstrap, IntervalOfAMeanHasTheKnownAnswer) {
  std::vector<double> v(100, 0.0);
  std::fill(v.begin() + 50, v.end(), 1.0);
  auto mean_of = [&](const std::vector<std::size_t>& idx) {
    double s = 0;
    for (std::size_t i : idx) s += v[i];
    return s / static_cast<double>(idx.size());
  };
  const Interval i = bootstrap_interval(v.size(), mean_of, {20000, 0.95, 7});
  ASSERT_TRUE(i.measured());
  EXPECT_NEAR(i.low, 0.40, 0.012);
  EXPECT_NEAR(i.high, 0.60, 0.012);
  // A 50% interval of the same: Binomial(100, 1/2)'s quartiles are 47 and 53.
  const Interval half = bootstrap_interval(v.size(), mean_of, {20000, 0.5, 7});
  EXPECT_NEAR(half.low, 0.47, 0.012);
  EXPECT_NEAR(half.high, 0.53, 0.012);
  // The same seed gives the same interval; another seed another (the resampling is seeded, not fixed).
  const Interval again = bootstrap_interval(v.size(), mean_of, {20000, 0.95, 7});
  EXPECT_EQ(again.low, i.low);
  EXPECT_EQ(again.high, i.high);
  const Interval other = bootstrap_interval(v.size(), mean_of, {200, 0.95, 8});
  const Interval first = bootstrap_interval(v.size(), mean_of, {200, 0.95, 7});
  EXPECT_TRUE(other.low != first.low || other.high != first.high);
}

TEST(Bootstrap, NothingToResampleIsNotMeasured) {
  auto constant = [](const std::vector<std::size_t>&) { return 0.25; };
  const Interval c = bootstrap_interval(10, constant);
  EXPECT_DOUBLE_EQ(c.low, 0.25);
  EXPECT_DOUBLE_EQ(c.high, 0.25);
  EXPECT_EQ(interval_text(c), "[0.250, 0.250]");
  EXPECT_FALSE(bootstrap_interval(1, constant).measured()) << "one unit has no spread to resample";
  EXPECT_FALSE(bootstrap_interval(0, constant).measured());
  auto never = [](const std::vector<std::size_t>&) { return kNotMeasured; };
  EXPECT_FALSE(bootstrap_interval(10, never).measured());
  EXPECT_EQ(interval_text(bootstrap_interval(10, never)), "n/a");
}

}  // namespace
}  // namespace densereward
