#include "core/runtime/drift_compensator.h"

#include <gtest/gtest.h>

#include "tests/core/scene_fixture.h"

namespace vantage {
namespace {

constexpr int64_t kFrameNs = 33'333'333;  // 30 fps
constexpr int64_t kSensorNs = 4'000'000;  // 250 Hz

struct Rig {
  SensorCalibration calibration;
  Mat3 R_VS;
  double thetaTW;
};

Rig makeRig() {
  Rig rig;
  rig.R_VS = fromEuler(1.0, -2.0, 3.0).transpose();
  rig.thetaTW = 25.0;
  const double thetaVW0 = 10.0;
  const Mat3 R_ST0 = sensorReading(rig.R_VS, rig.thetaTW, Ry(thetaVW0));
  rig.calibration =
      SensorCalibration::fromAlignment(thetaVW0, R_ST0, toEuler(rig.R_VS.transpose()).azimuthDeg);
  return rig;
}

Mat3 truthAt(int64_t tNs) {
  const double t = tNs * 1e-9;
  return fromEuler(0.5 * std::sin(t), 2.0 * std::sin(0.7 * t), 10.0 + 8.0 * t);
}

// The sensor reads the truth through the mounting, with an azimuth drift in world terms.
SensorSample sample(const Rig& rig, int64_t tNs, double driftDeg) {
  const Mat3 drifted = truthAt(tNs) * Ry(driftDeg);
  return {tNs, toQuat(sensorReading(rig.R_VS, rig.thetaTW, drifted))};
}

TEST(DriftCompensator, ReplayCorrectsDriftFromSensorAndFrames) {
  const PanoramaCamera view(test::cityPanorama(), CameraIntrinsics::paperCamera());
  std::vector<Landmark> landmarks;
  for (double az : {0.0, 25.0, 50.0}) {
    auto picked = test::pickLandmarks(view, fromEuler(0, 0, az), 4, int(landmarks.size()));
    landmarks.insert(landmarks.end(), picked.begin(), picked.end());
  }
  const Rig rig = makeRig();
  DriftCompensator compensator(view.intrinsics(), rig.calibration, landmarks, CompensatorOptions{},
                               /*dropFramesWhenBusy=*/false);
  EXPECT_FALSE(compensator.sensorOrientation(0));
  const double driftDeg = 0.25;
  int64_t sensorT = 0;
  for (int f = 0; f < 90; ++f) {
    const int64_t frameT = f * kFrameNs;
    for (; sensorT <= frameT; sensorT += kSensorNs)
      compensator.addSensorSample(sample(rig, sensorT, driftDeg));
    compensator.addFrame(frameT, view.render(truthAt(frameT)));
  }
  compensator.flush();
  // Samples just past the last frame, so that it is interpolated rather than held.
  for (int k = 0; k < 3; ++k, sensorT += kSensorNs)
    compensator.addSensorSample(sample(rig, sensorT, driftDeg));
  const CompensatorStats stats = compensator.stats();
  EXPECT_EQ(stats.framesProcessed, 90);
  EXPECT_EQ(stats.framesDropped, 0);
  EXPECT_GT(stats.updates, 30);

  const int64_t t = 89 * kFrameNs;
  const Mat3 uncorrected = *compensator.sensorOrientation(t);
  const Mat3 corrected = *compensator.correctedOrientation(t);
  EXPECT_NEAR(rotationAngleDeg(uncorrected, truthAt(t)), driftDeg, 0.01);
  EXPECT_LT(rotationAngleDeg(corrected, truthAt(t)), 0.02);
  ASSERT_TRUE(compensator.takeResult());
  EXPECT_FALSE(compensator.takeResult());  // taken
}

TEST(DriftCompensator, SensorOrientationInterpolatesBetweenSamples) {
  const Rig rig = makeRig();
  DriftCompensator compensator(CameraIntrinsics::paperCamera(), rig.calibration, {},
                               CompensatorOptions{});
  for (int64_t t = 0; t <= 400'000'000; t += 40'000'000)
    compensator.addSensorSample(sample(rig, t, 0));
  // Between samples (10 ms into a 40 ms gap) the slerp is within the motion's curvature.
  const int64_t t = 130'000'000;
  EXPECT_LT(rotationAngleDeg(*compensator.sensorOrientation(t), truthAt(t)), 0.01);
  // Out-of-order samples are ignored.
  compensator.addSensorSample(sample(rig, 10, 5.0));
  EXPECT_LT(rotationAngleDeg(*compensator.sensorOrientation(t), truthAt(t)), 0.01);
  // Past the newest sample the last turn goes on (a frame between two samples gets where the
  // head is, not where it was), for at most 100 ms: 900 ms gives what 500 ms gives.
  EXPECT_LT(rotationAngleDeg(*compensator.sensorOrientation(420'000'000), truthAt(420'000'000)),
            0.02);
  EXPECT_GT(rotationAngleDeg(truthAt(400'000'000), truthAt(420'000'000)), 0.1);
  EXPECT_LT(rotationAngleDeg(*compensator.sensorOrientation(900'000'000),
                             *compensator.sensorOrientation(500'000'000)),
            1e-9);
}

TEST(DriftCompensator, SensorOrientationIsTakenAtTheFrameTimePlusTheLatency) {
  Rig rig = makeRig();
  rig.calibration.sensorLatencyMs = 12.0;
  DriftCompensator compensator(CameraIntrinsics::paperCamera(), rig.calibration, {},
                               CompensatorOptions{});
  // The sample stamped t reports the orientation of t - 12 ms (the head turns at 8 deg/s).
  for (int64_t t = 0; t <= 400'000'000; t += kSensorNs) {
    const Mat3 past = truthAt(t - 12'000'000);
    compensator.addSensorSample({t, toQuat(sensorReading(rig.R_VS, rig.thetaTW, past))});
  }
  for (int64_t t : {int64_t{100'000'000}, int64_t{250'000'000}, int64_t{398'000'000}})
    EXPECT_LT(rotationAngleDeg(*compensator.sensorOrientation(t), truthAt(t)), 0.002) << t;
  // Without the latency it would be 12 ms behind: about 0.1 deg.
  EXPECT_GT(rotationAngleDeg(truthAt(250'000'000), truthAt(238'000'000)), 0.09);
}

TEST(DriftCompensator, LiveModeDropsFramesInsteadOfWaiting) {
  const PanoramaCamera view(test::cityPanorama(), CameraIntrinsics::paperCamera());
  auto landmarks = test::pickLandmarks(view, fromEuler(0, 0, 10), 8);
  const Rig rig = makeRig();
  DriftCompensator compensator(view.intrinsics(), rig.calibration, landmarks, CompensatorOptions{});
  const cv::Mat frame = view.render(truthAt(0));
  compensator.addSensorSample(sample(rig, 0, 0.1));
  // Hand in frames far faster than matching runs: addFrame never waits, old frames go.
  for (int i = 0; i < 200; ++i) {
    compensator.addFrame(0, frame);
    ASSERT_TRUE(compensator.correctedOrientation(0));
  }
  compensator.flush();
  const CompensatorStats stats = compensator.stats();
  EXPECT_EQ(stats.framesProcessed + stats.framesDropped, 200);
  EXPECT_GT(stats.framesDropped, 0);
}

TEST(DriftCompensator, InjectedCorrectionIsPulledBack) {
  const PanoramaCamera view(test::cityPanorama(), CameraIntrinsics::paperCamera());
  auto landmarks = test::pickLandmarks(view, fromEuler(0, 0, 10), 8);
  const Rig rig = makeRig();
  DriftCompensator compensator(view.intrinsics(), rig.calibration, landmarks, CompensatorOptions{},
                               false);
  compensator.setCorrection({0.3, 0, 0});  // as the tool's "inject drift" does
  EXPECT_NEAR(compensator.correction().azimuthDeg, 0.3, 1e-12);
  for (int f = 0; f < 30; ++f) {
    const int64_t t = f * kFrameNs;
    compensator.addSensorSample(sample(rig, t, 0.0));
    compensator.addFrame(t, view.render(truthAt(t)));
  }
  compensator.flush();
  EXPECT_NEAR(compensator.correction().azimuthDeg, 0.0, 0.02);
}

}  // namespace
}  // namespace vantage
