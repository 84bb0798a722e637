#include "core/math/timed_interpolation.h"

#include <gtest/gtest.h>

#include <vector>

namespace vantage {
namespace {

struct Stamped {
  int64_t tNs;
  Quat q;
};

Quat quatOf(const Stamped& s) { return s.q; }

// A rotation at a constant rate about a fixed axis is exactly what slerp interpolates:
// sampled every 10 ms, it is recovered between the samples.
TEST(TimedInterpolation, RecoversAConstantRateRotationBetweenSamples) {
  const Vec3 axis = Vec3(0.3, 1.0, -0.2).normalized();
  const double radPerNs = 0.5e-9;  // 0.5 rad/s
  auto truth = [&](int64_t tNs) {
    return Quat(Eigen::AngleAxisd(radPerNs * static_cast<double>(tNs), axis));
  };
  std::vector<Stamped> samples;
  for (int64_t t = 0; t <= 1'000'000'000; t += 10'000'000) samples.push_back({t, truth(t)});
  for (int64_t t = 0; t <= 1'000'000'000; t += 3'333'331) {
    const std::optional<Quat> q = slerpAtTime(samples, t, quatOf, OutsideSpan::kNone);
    ASSERT_TRUE(q);
    EXPECT_LT(q->angularDistance(truth(t)), 1e-12) << t;
  }
  // At a sample's own time: that sample, bit for bit.
  const std::optional<Quat> at = slerpAtTime(samples, 500'000'000, quatOf, OutsideSpan::kNone);
  EXPECT_EQ(at->coeffs(), samples[50].q.coeffs());
}

TEST(TimedInterpolation, OutsideTheSpanNothingOrTheEnds) {
  const std::vector<Stamped> samples = {{100, Quat(Eigen::AngleAxisd(0.1, Vec3::UnitY()))},
                                        {200, Quat(Eigen::AngleAxisd(0.2, Vec3::UnitY()))}};
  EXPECT_FALSE(slerpAtTime(samples, 99, quatOf, OutsideSpan::kNone));
  EXPECT_FALSE(slerpAtTime(samples, 201, quatOf, OutsideSpan::kNone));
  EXPECT_EQ(slerpAtTime(samples, 50, quatOf, OutsideSpan::kHold)->coeffs(), samples[0].q.coeffs());
  EXPECT_EQ(slerpAtTime(samples, 900, quatOf, OutsideSpan::kHold)->coeffs(), samples[1].q.coeffs());
  EXPECT_EQ(slerpAtTime(samples, 200, quatOf, OutsideSpan::kNone)->coeffs(), samples[1].q.coeffs());
  EXPECT_FALSE(slerpAtTime(std::vector<Stamped>{}, 0, quatOf, OutsideSpan::kHold));
}

}  // namespace
}  // namespace vantage
