#include "core/math/error_stats.h"

#include <algorithm>
#include <cmath>

namespace vantage {

namespace {

void dropNaN(std::vector<double>& v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
}

// The quantile of values already sorted and free of NaN.
double sortedPercentile(const std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const double rank = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

double percentile(std::vector<double> values, double p) {
  dropNaN(values);
  std::sort(values.begin(), values.end());
  return sortedPercentile(values, p);
}

ErrorStats summarizeErrors(std::vector<double> values) {
  dropNaN(values);
  std::sort(values.begin(), values.end());
  ErrorStats s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  s.median = sortedPercentile(values, 0.5);
  s.p95 = sortedPercentile(values, 0.95);
  s.p99 = sortedPercentile(values, 0.99);
  s.max = values.back();
  return s;
}

double fitSlope(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = std::min(x.size(), y.size());
  if (n < 2) return 0.0;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  return sxx > 0 ? sxy / sxx : 0.0;
}

}  // namespace vantage
