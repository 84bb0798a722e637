// The sensor continued past its newest sample: a constant-rate turn synthesised at 250 Hz
// must be recovered exactly ahead of the newest sample, within the stream by slerp, and held
// where there is no rate to continue.
#include "core/sensor/sensor_extrapolation.h"

#include <gtest/gtest.h>

#include <vector>

namespace vantage {
namespace {

constexpr int64_t kStepNs = 4'000'000;  // 250 Hz

// A turn about a tilted axis at rateDegPerSec, from a tilted start.
Quat turnAt(double tSec, double rateDegPerSec) {
  const Vec3 axis = Vec3(0.2, 1.0, -0.1).normalized();
  const Quat start = toQuat(fromEuler(2.0, -5.0, 30.0));
  return (Quat(Eigen::AngleAxisd(degToRad(rateDegPerSec * tSec), axis)) * start).normalized();
}

std::vector<SensorSample> turnSamples(int count, double rateDegPerSec) {
  std::vector<SensorSample> s;
  for (int k = 0; k < count; ++k) {
    const int64_t t = k * kStepNs;
    s.push_back({t, turnAt(static_cast<double>(t) * 1e-9, rateDegPerSec)});
  }
  return s;
}

double angleDeg(const Quat& a, const Quat& b) { return rotationAngleDeg(toMatrix(a), toMatrix(b)); }

TEST(SensorExtrapolation, ContinuesAConstantRateTurnPastTheNewestSample) {
  const std::vector<SensorSample> s = turnSamples(50, 60.0);
  const int64_t newest = s.back().tNs;
  for (int64_t ahead : {1'000'000, 2'670'000, 10'000'000, 40'000'000}) {
    const std::optional<Quat> q = sensorAtOrAhead(s, newest + ahead);
    ASSERT_TRUE(q);
    EXPECT_LT(angleDeg(*q, turnAt(static_cast<double>(newest + ahead) * 1e-9, 60.0)), 1e-6)
        << ahead;
    // Held, it would be 60 deg/s times the gap off.
    EXPECT_GT(angleDeg(s.back().R_ST, turnAt(static_cast<double>(newest + ahead) * 1e-9, 60.0)),
              0.05);
  }
}

TEST(SensorExtrapolation, InterpolatesInsideAndHoldsBeforeTheFirstSample) {
  const std::vector<SensorSample> s = turnSamples(50, 45.0);
  const std::optional<Quat> inside = sensorAtOrAhead(s, 10 * kStepNs + 1'500'000);
  ASSERT_TRUE(inside);
  EXPECT_LT(angleDeg(*inside, turnAt((10 * kStepNs + 1'500'000) * 1e-9, 45.0)), 1e-6);
  const std::optional<Quat> before = sensorAtOrAhead(s, -20'000'000);
  ASSERT_TRUE(before);
  EXPECT_LT(angleDeg(*before, s.front().R_ST), 1e-9);
  EXPECT_FALSE(sensorAtOrAhead({}, 0));
}

TEST(SensorExtrapolation, HoldsWithoutARateAndCapsHowFarItGoes) {
  // One sample: nothing to continue.
  const std::vector<SensorSample> one = turnSamples(1, 60.0);
  EXPECT_LT(angleDeg(*sensorAtOrAhead(one, 10'000'000), one.front().R_ST), 1e-9);

  // Two samples a second apart (a silent sensor) give no rate.
  std::vector<SensorSample> gap = {{0, turnAt(0.0, 60.0)}, {1'000'000'000, turnAt(1.0, 60.0)}};
  EXPECT_LT(angleDeg(*sensorAtOrAhead(gap, 1'010'000'000), gap.back().R_ST), 1e-9);

  // Beyond maxPredictionNs the turn stops where the cap is.
  const std::vector<SensorSample> s = turnSamples(50, 30.0);
  PredictorOptions o;
  o.maxPredictionNs = 20'000'000;
  const int64_t newest = s.back().tNs;
  const SensorPrediction p = continueTurn(&s[s.size() - 6], s.back(), newest + 80'000'000, o);
  EXPECT_TRUE(p.capped);
  EXPECT_EQ(p.aheadNs, 20'000'000);
  EXPECT_NEAR(p.rateDegPerSec, 30.0, 1e-6);
  EXPECT_LT(angleDeg(p.R_ST, turnAt((newest + 20'000'000) * 1e-9, 30.0)), 1e-6);
}

}  // namespace
}  // namespace vantage
