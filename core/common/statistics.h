// The small statistics the reports share: correlations (Spearman with ties averaged, Pearson),
// the value-order correlation, means with their sample standard deviation and standard error, and
// how a metric is printed. A metric over nothing is kNotMeasured (NaN), printed "n/a", never 0.
#pragma once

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

}  // namespace densereward
