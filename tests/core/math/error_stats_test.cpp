#include "core/math/error_stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vantage {
namespace {

TEST(ErrorStats, PercentilesInterpolateBetweenOrderStatistics) {
  // Sorted: 1 2 3 4; rank p * 3.
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(percentile({5, 1, 3}, 0.5), 3.0);
  // 0..100: the p-quantile is 100 p.
  std::vector<double> v;
  for (int i = 100; i >= 0; --i) v.push_back(i);
  EXPECT_NEAR(percentile(v, 0.95), 95.0, 1e-12);
  EXPECT_NEAR(percentile(v, 0.99), 99.0, 1e-12);
  // 0..9: rank 0.95 * 9 = 8.55.
  EXPECT_NEAR(percentile({9, 8, 7, 6, 5, 4, 3, 2, 1, 0}, 0.95), 8.55, 1e-12);
}

TEST(ErrorStats, SummaryIgnoresNaNAndHandlesEmpty) {
  const ErrorStats s = summarizeErrors({2.0, NAN, 10.0, 4.0, 0.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.max, 10.0);
  EXPECT_NEAR(s.p95, 4.0 + 0.85 * 6.0, 1e-12);  // rank 2.85 of 0 2 4 10
  EXPECT_NEAR(s.p99, 4.0 + 0.97 * 6.0, 1e-12);
  const ErrorStats none = summarizeErrors({});
  EXPECT_EQ(none.count, 0);
  EXPECT_EQ(none.median, 0.0);
  EXPECT_EQ(percentile({NAN}, 0.5), 0.0);
}

TEST(ErrorStats, SlopeOfALineIsRecovered) {
  std::vector<double> x, y;
  for (int i = 0; i < 50; ++i) {
    x.push_back(0.1 * i);
    y.push_back(3.0 - 7.5 * 0.1 * i + (i % 2 ? 0.01 : -0.01));
  }
  EXPECT_NEAR(fitSlope(x, y), -7.5, 0.01);
  EXPECT_EQ(fitSlope({1.0}, {2.0}), 0.0);
  EXPECT_EQ(fitSlope({1.0, 1.0}, {2.0, 3.0}), 0.0);
}

}  // namespace
}  // namespace vantage
