// recordFrame, the per-frame step of Replay and LiveVerification: the frame's result when it
// is that frame's, the orientations, and the errors only with both sensor and truth.
#include "core/replay/replay_frame.h"

#include <gtest/gtest.h>

#include "core/vision/landmark.h"

namespace vantage {
namespace {

Site siteWithOneLandmark(const Mat3& R_VW) {
  Site site;
  site.camera = CameraIntrinsics::paperCamera();
  Landmark lm;
  // Near the grid point (359.5, 279.5).
  lm.directionC0 = landmarkDirection(PinholeCamera(site.camera), Vec2(362.0, 275.0), R_VW);
  site.landmarks = {lm};
  return site;
}

TEST(RecordFrame, TakesTheFramesResultAndMeasuresWithTruth) {
  const Mat3 R_true = fromEuler(0.5, -3.0, 40.0);
  const CheckPoints checkPoints(siteWithOneLandmark(R_true));
  FrameResult result;
  result.tNs = 1000;
  result.visible = 1;
  result.reliable = 1;
  result.used = 1;
  result.updated = true;
  result.costUs = 12.5;
  result.after.azimuthDeg = 1.5;
  DriftCorrection current;
  current.azimuthDeg = -7.0;  // not this frame's: ignored
  const Mat3 R_sensor = fromEuler(0.5, -3.0, 38.5);

  const ReplayFrame r = recordFrame(checkPoints, 1000, result, current, R_sensor, R_true);
  EXPECT_EQ(r.tNs, 1000);
  EXPECT_EQ(r.frameIndex, 0);
  EXPECT_TRUE(r.hasSensor && r.hasTruth && r.updated);
  EXPECT_EQ(r.used, 1);
  EXPECT_EQ(r.costUs, 12.5);
  EXPECT_EQ(r.correction.azimuthDeg, 1.5);
  EXPECT_TRUE(r.correctedR_VW.isApprox(result.after.apply(R_sensor)));
  const FrameErrors e = checkPoints.measure(R_true, R_sensor, result.after);
  EXPECT_EQ(r.checkPoints, static_cast<int>(e.points.size()));
  EXPECT_EQ(r.checkPoints, 47);  // the landmark takes one grid point
  EXPECT_EQ(r.uncorrected.meanPx, e.uncorrected.meanPx);
  EXPECT_EQ(r.corrected.maxDeg, e.corrected.maxDeg);
  EXPECT_GT(r.uncorrected.meanPx, 10.0);
  EXPECT_LT(r.corrected.maxPx, 1e-6);
  EXPECT_NEAR(r.uncorrectedAzimuthErrorDeg, -1.5, 1e-9);
}

TEST(RecordFrame, WithoutTheFramesResultSensorOrTruth) {
  const Mat3 R_true = fromEuler(0.0, 0.0, 10.0);
  const CheckPoints checkPoints(siteWithOneLandmark(R_true));
  DriftCorrection current;
  current.pitchDeg = 0.25;
  FrameResult older;
  older.tNs = 900;
  older.used = 3;

  // Another frame's result (or none): nothing matched, the compensator's correction holds.
  for (const std::optional<FrameResult>& result :
       {std::optional<FrameResult>(older), std::optional<FrameResult>()}) {
    const ReplayFrame r = recordFrame(checkPoints, 1000, result, current, R_true, R_true);
    EXPECT_EQ(r.used, 0);
    EXPECT_FALSE(r.updated);
    EXPECT_EQ(r.correction.pitchDeg, 0.25);
    EXPECT_TRUE(r.hasTruth);
    EXPECT_LT(r.uncorrected.maxPx, 1e-9);
    EXPECT_GT(r.corrected.meanPx, 1.0);
  }
  // Before the first sensor sample: no orientation, no error even with truth.
  const ReplayFrame noSensor =
      recordFrame(checkPoints, 1000, std::nullopt, current, std::nullopt, R_true);
  EXPECT_FALSE(noSensor.hasSensor || noSensor.hasTruth);
  EXPECT_EQ(noSensor.checkPoints, 0);
  // Without truth: the orientations, no error.
  const ReplayFrame noTruth =
      recordFrame(checkPoints, 1000, std::nullopt, current, R_true, std::nullopt);
  EXPECT_TRUE(noTruth.hasSensor);
  EXPECT_FALSE(noTruth.hasTruth);
  EXPECT_EQ(noTruth.checkPoints, 0);
  EXPECT_TRUE(noTruth.sensorR_VW.isApprox(R_true));
}

}  // namespace
}  // namespace vantage
