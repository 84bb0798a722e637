// The predictor against a body turning at a known constant rate: predictions match the
// turn a little ahead, hold past the cap, and know no rate after a gap.
#include "core/field/orientation_predictor.h"

#include <gtest/gtest.h>

#include "core/math/rotation.h"

namespace vantage {
namespace {

// R_ST(t) of a body turning at rateDegPerSec about axis (in S): Exp(-w t) R0, passive.
Quat turningAt(double rateDegPerSec, const Vec3& axis, int64_t tNs, const Quat& R0) {
  const double angle = degToRad(rateDegPerSec) * static_cast<double>(tNs) * 1e-9;
  return (Quat(Eigen::AngleAxisd(-angle, axis.normalized())) * R0).normalized();
}

TEST(OrientationPredictor, FollowsAConstantTurnAhead) {
  const Vec3 axis(0.2, 1.0, -0.1);
  const Quat R0 = toQuat(fromEuler(3, -5, 40));
  OrientationPredictor p;
  EXPECT_FALSE(p.predict(0));
  for (int64_t i = 0; i <= 50; ++i) {
    const int64_t t = i * 4'000'000;  // 250 Hz
    p.add({t, turningAt(60.0, axis, t, R0)});
  }
  const int64_t newest = 50 * 4'000'000;
  for (const int64_t aheadNs : {int64_t(0), int64_t(500'000), int64_t(4'000'000),
                                int64_t(20'000'000), int64_t(100'000'000)}) {
    const std::optional<SensorPrediction> s = p.predict(newest + aheadNs);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->newestTNs, newest);
    EXPECT_EQ(s->aheadNs, aheadNs);
    EXPECT_FALSE(s->capped);
    EXPECT_NEAR(s->rateDegPerSec, 60.0, 1e-6);
    const Quat truth = turningAt(60.0, axis, newest + aheadNs, R0);
    EXPECT_LT(truth.angularDistance(s->R_ST), 1e-9) << aheadNs;
  }
  // Past the cap, held at the cap.
  const std::optional<SensorPrediction> far = p.predict(newest + 500'000'000);
  EXPECT_TRUE(far->capped);
  EXPECT_EQ(far->aheadNs, PredictorOptions{}.maxPredictionNs);
  EXPECT_LT(turningAt(60.0, axis, newest + far->aheadNs, R0).angularDistance(far->R_ST), 1e-9);
  // Before the newest sample: the newest sample itself (callers interpolate for those).
  EXPECT_LT(p.predict(newest - 1'000'000)->R_ST.angularDistance(turningAt(60, axis, newest, R0)),
            1e-12);
}

TEST(OrientationPredictor, HoldsWithOneSampleOrAfterAGap) {
  OrientationPredictor p;
  const Quat q = toQuat(fromEuler(0, 0, 10));
  p.add({1'000'000'000, q});
  EXPECT_EQ(p.predict(1'050'000'000)->rateDegPerSec, 0.0);
  EXPECT_LT(p.predict(1'050'000'000)->R_ST.angularDistance(q), 1e-12);
  // The next sample a second later: the head may have stopped meanwhile, no rate.
  const Quat later = toQuat(fromEuler(0, 0, 30));
  p.add({2'000'000'000, later});
  EXPECT_EQ(p.predict(2'050'000'000)->rateDegPerSec, 0.0);
  EXPECT_LT(p.predict(2'050'000'000)->R_ST.angularDistance(later), 1e-12);
  p.add({1'500'000'000, q});  // older than the newest: ignored
  EXPECT_EQ(*p.newestTNs(), 2'000'000'000);
}

}  // namespace
}  // namespace vantage
