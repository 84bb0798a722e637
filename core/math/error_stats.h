// Order statistics of a run's per-frame values (registration error, correction cost).
#pragma once

#include <vector>

namespace vantage {

// The p-quantile (p in [0, 1]) with linear interpolation between order statistics: the
// value at rank p * (n - 1) of the sorted values (NumPy's default, R's type 7), so the
// median of {1, 2, 3, 4} is 2.5. NaN values are ignored; 0 when no value is left.
double percentile(std::vector<double> values, double p);

struct ErrorStats {
  int count = 0;  // finite values summarised
  double mean = 0.0;
  double median = 0.0;
  double p95 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};

// Everything above in one sort; NaN values are ignored.
ErrorStats summarizeErrors(std::vector<double> values);

// Least-squares slope dy/dx of the pairs (x_i, y_i); 0 with fewer than two distinct x.
double fitSlope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace vantage
