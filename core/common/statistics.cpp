#include "core/common/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

namespace densereward {
namespace {

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double avg = 0.5 * static_cast<double>(i + j);  // ties share the average rank
    for (size_t k = i; k <= j; ++k) r[order[k]] = avg;
    i = j + 1;
  }
  return r;
}

}  // namespace

std::string metric_text(double v, int digits) {
  if (std::isnan(v)) return "n/a";
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return kNotMeasured;
  const double ma = std::accumulate(a.begin(), a.begin() + static_cast<long>(n), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.begin() + static_cast<long>(n), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  if (saa <= 0 || sbb <= 0) return kNotMeasured;  // a constant has no correlation, not a zero one
  return sab / std::sqrt(saa * sbb);
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) { return pearson(ranks(a), ranks(b)); }

double value_order_correlation(const std::vector<double>& p) {
  std::vector<double> time(p.size());
  std::iota(time.begin(), time.end(), 0.0);
  return spearman(p, time);
}

MeanSpread mean_spread(const std::vector<double>& v) {
  MeanSpread m;
  m.n = v.size();
  if (v.empty()) return m;
  m.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  if (v.size() < 2) return m;
  double q = 0;
  for (double x : v) q += (x - m.mean) * (x - m.mean);
  m.sd = std::sqrt(q / static_cast<double>(v.size() - 1));
  m.se = m.sd / std::sqrt(static_cast<double>(v.size()));
  return m;
}

std::string interval_text(const Interval& i, int digits) {
  if (!i.measured()) return "n/a";
  return "[" + metric_text(i.low, digits) + ", " + metric_text(i.high, digits) + "]";
}

Interval bootstrap_interval(std::size_t units, const std::function<double(const std::vector<std::size_t>&)>& statistic,
                            const BootstrapOptions& o) {
  Interval interval;
  if (units < 2 || o.resamples < 1) return interval;
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, units - 1);
  std::vector<std::size_t> sample(units);
  std::vector<double> values;
  values.reserve(static_cast<size_t>(o.resamples));
  for (int r = 0; r < o.resamples; ++r) {
    for (std::size_t& s : sample) s = pick(rng);
    const double v = statistic(sample);
    if (!std::isnan(v)) values.push_back(v);
  }
  if (values.empty()) return interval;
  std::sort(values.begin(), values.end());
  // The q-quantile interpolated between the order statistics around (n - 1) q.
  auto quantile = [&](double q) {
    const double at = q * static_cast<double>(values.size() - 1);
    const auto below = static_cast<size_t>(std::floor(at));
    const size_t above = std::min(below + 1, values.size() - 1);
    return values[below] + (at - static_cast<double>(below)) * (values[above] - values[below]);
  };
  interval.low = quantile((1.0 - o.level) / 2.0);
  interval.high = quantile(1.0 - (1.0 - o.level) / 2.0);
  return interval;
}

}  // namespace densereward
