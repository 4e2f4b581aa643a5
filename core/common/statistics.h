// The small statistics the reports share: correlations (Spearman with ties averaged, Pearson),
// the value-order correlation, means with their sample standard deviation and standard error, and
// how a metric is printed, and percentile bootstrap intervals. A metric over nothing is
// kNotMeasured (NaN), printed "n/a", never 0.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace densereward {

inline constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();
// "0.123" with `digits` decimals, or "n/a" for kNotMeasured.
std::string metric_text(double v, int digits = 3);

// Spearman rank correlation (average ranks for ties) and Pearson correlation; kNotMeasured when
// undefined (fewer than two values, or one of them constant), never 0.
double spearman(const std::vector<double>& a, const std::vector<double>& b);
double pearson(const std::vector<double>& a, const std::vector<double>& b);
// Value-order correlation: the Spearman correlation of predictions with time (ties share their
// average rank, so a plateau in a rising one costs a little; a constant prediction has none).
double value_order_correlation(const std::vector<double>& predictions);

// The mean of `v` (kNotMeasured when empty), its sample standard deviation (kNotMeasured below two
// values) and the standard error of the mean (sd / sqrt(n)).
struct MeanSpread {
  double mean = kNotMeasured, sd = kNotMeasured, se = kNotMeasured;
  std::size_t n = 0;
};
MeanSpread mean_spread(const std::vector<double>& v);

// A two-sided interval; both ends kNotMeasured where none could be estimated.
struct Interval {
  double low = kNotMeasured, high = kNotMeasured;
  [[nodiscard]] bool measured() const { return low == low && high == high; }
};
// "[0.041, 0.052]", or "n/a".
std::string interval_text(const Interval& i, int digits = 3);

struct BootstrapOptions {
  int resamples = 2000;
  double level = 0.95;
  std::uint64_t seed = 0;  // the same units, statistic and seed give the same interval
};
// The percentile bootstrap interval of a statistic over `units` independent units (episodes,
// scenes): `options.resamples` times, `units` indices are drawn with replacement and `statistic`
// maps them (with repeats) to a value; the interval holds the central `level` share of those values
// (quantiles interpolated linearly between order statistics). Resamples whose statistic is not
// measured (NaN) are left out; fewer than two units, or no measured resample, give no interval.
// Hand-written: a few lines over std::mt19937_64, where Boost's and GSL's resamplers would bring a
// dependency for this one function.
Interval bootstrap_interval(std::size_t units, const std::function<double(const std::vector<std::size_t>&)>& statistic,
                            const BootstrapOptions& options = {});

}  // namespace densereward
