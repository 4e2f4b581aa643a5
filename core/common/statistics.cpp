#include "core/common/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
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

}  // namespace densereward
