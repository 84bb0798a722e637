// The views kept for the edge fit (core/calibration/edge_views.h): still frames at new
// orientations, a full set widened rather than crowded, and the advice on tilt.
#include "core/calibration/edge_views.h"

#include <gtest/gtest.h>

#include <vector>

namespace vantage {
namespace {

constexpr int64_t kMs = 1'000'000;

// 250 Hz samples over the second before tNs, the sensor turning at rateDegPerSec in azimuth
// to end at R_ST.
std::vector<SensorSample> samples(int64_t tNs, const Mat3& R_ST, double rateDegPerSec = 0.0) {
  std::vector<SensorSample> out;
  for (int k = 250; k >= 0; --k) {
    const int64_t t = tNs - k * 4 * kMs;
    const double back = rateDegPerSec * static_cast<double>(tNs - t) * 1e-9;
    out.push_back({t, toQuat(R_ST * Ry(back))});
  }
  return out;
}

const cv::Mat kFrame(4, 4, CV_32F, cv::Scalar(0));

TEST(EdgeViews, KeepsStillFramesAtNewOrientationsOnly) {
  EdgeViewCollector c;
  int64_t t = 2000 * kMs;
  const Mat3 a = fromEuler(5, 10, -70);
  EXPECT_EQ(c.offer(t, kFrame, {}, 100), ViewOffer::kNoSensor);
  EXPECT_EQ(c.offer(t, kFrame, samples(t, a, 30.0), 100), ViewOffer::kMoving);
  EXPECT_EQ(c.offer(t, kFrame, samples(t, a, 0.5), 10), ViewOffer::kFewEdges);
  EXPECT_EQ(c.offer(t, kFrame, samples(t, a, 0.5), 100, 12.5), ViewOffer::kKept);
  ASSERT_EQ(c.views().size(), 1u);
  EXPECT_LT(rotationAngleDeg(c.views()[0].R_ST, a), 1e-6);
  EXPECT_EQ(c.views()[0].tNs, t);
  EXPECT_EQ(c.views()[0].azimuthTurnedDeg, 12.5);
  t += 500 * kMs;
  EXPECT_EQ(c.offer(t, kFrame, samples(t, fromEuler(5, 11, -70)), 100), ViewOffer::kSeen);
  EXPECT_EQ(c.offer(t, kFrame, samples(t, fromEuler(-5, 10, -70)), 100), ViewOffer::kKept);
  EXPECT_EQ(c.views().size(), 2u);
  c.clear();
  EXPECT_TRUE(c.views().empty());
}

TEST(EdgeViews, AFullSetGivesUpItsMostCrowdedViewForOneThatWidensIt) {
  EdgeViewRules rules;
  rules.maxViews = 3;
  EdgeViewCollector c(rules);
  const int64_t t = 2000 * kMs;
  for (double az : {0.0, 4.0, 20.0})
    ASSERT_EQ(c.offer(t, kFrame, samples(t, Ry(az)), 100), ViewOffer::kKept);
  EXPECT_EQ(c.offer(t, kFrame, samples(t, Ry(7.5)), 100), ViewOffer::kSeen);  // no wider
  EXPECT_EQ(c.offer(t, kFrame, samples(t, Ry(40.0)), 100), ViewOffer::kReplaced);
  ASSERT_EQ(c.views().size(), 3u);
  std::vector<double> kept;
  for (const EdgeView& v : c.views()) kept.push_back(toEuler(v.R_ST).azimuthDeg);
  // 0 or 4 gave way (each 4 deg from the other); 20 and 40 stay.
  EXPECT_NEAR(std::abs(kept[0]) + std::abs(kept[1]) + std::abs(kept[2]), 64.0, 4.0 + 1e-6);
}

TEST(EdgeViews, SpreadAndAdviceSayWhetherThetaSVCanShow) {
  EdgeViewCollector c;
  const int64_t t = 2000 * kMs;
  const SensorCalibration identity;  // R_VW = R_ST
  for (double az : {-80.0, -70.0, -60.0, -50.0})
    c.offer(t, kFrame, samples(t, fromEuler(0.0, 1.0, az)), 100);
  EdgeViewSpread s = c.spread(identity);
  EXPECT_EQ(s.views, 4);
  EXPECT_NEAR(s.largestTiltDeg, 1.0, 1e-9);
  EXPECT_NE(edgeViewAdvice(s, 4).find("lean at most 1.0 deg"), std::string::npos);
  EXPECT_NE(edgeViewAdvice(s, 6).find("2 more view(s) needed"), std::string::npos);
  c.offer(t, kFrame, samples(t, fromEuler(12.0, -3.0, -65.0)), 100);
  s = c.spread(identity);
  EXPECT_NEAR(s.rollSpreadDeg, 12.0, 1e-9);
  EXPECT_NEAR(s.pitchSpreadDeg, 4.0, 1e-9);
  EXPECT_GT(s.largestTiltDeg, 12.0);
  EXPECT_EQ(edgeViewAdvice(s, 4), "");
}

}  // namespace
}  // namespace vantage
