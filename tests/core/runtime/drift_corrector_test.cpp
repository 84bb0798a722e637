#include "core/runtime/drift_corrector.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "tests/core/scene_fixture.h"

namespace vantage {
namespace {

// Landmarks captured at the truth around azimuth 0..60, then frames rendered at the truth
// while the "sensor" reports the truth with injected errors.
class DriftCorrectorTest : public ::testing::Test {
 protected:
  DriftCorrectorTest()
      : view_(test::cityPanorama(), CameraIntrinsics::paperCamera()), camera_(view_.intrinsics()) {
    for (double az : {0.0, 30.0, 60.0}) {
      auto picked =
          test::pickLandmarks(view_, fromEuler(0, 0, az), 4, static_cast<int>(landmarks_.size()));
      landmarks_.insert(landmarks_.end(), picked.begin(), picked.end());
    }
  }

  // Truth along a slow pan from azimuth 10 to 50 with a little pitch and the given roll.
  static Mat3 truthAt(int frame, double rollDeg = 0.0) {
    return fromEuler(rollDeg, 2.0 * std::sin(frame * 0.05), 10.0 + 0.4 * frame);
  }

  PanoramaCamera view_;
  PinholeCamera camera_;
  std::vector<Landmark> landmarks_;
};

TEST_F(DriftCorrectorTest, ConvergesOnConstantAzimuthOffset) {
  ASSERT_GE(landmarks_.size(), 8u);
  DriftCorrector corrector(view_.intrinsics(), landmarks_, CompensatorOptions{});
  const double driftDeg = 0.3;  // within the +-5 px window (0.38 deg)
  for (int f = 0; f < 60; ++f) {
    const Mat3 truth = truthAt(f);
    const EulerZXY e = toEuler(truth);
    const Mat3 sensor = fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + driftDeg);
    const FrameResult r = corrector.processFrame(f, view_.render(truth), sensor);
    EXPECT_GE(r.visible, 2) << f;
  }
  EXPECT_NEAR(corrector.correction().azimuthDeg, -driftDeg, 0.02);
  const Mat3 last = truthAt(59);
  const EulerZXY e = toEuler(last);
  const Mat3 corrected =
      corrector.correction().apply(fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + driftDeg));
  EXPECT_LT(rotationAngleDeg(corrected, last), 0.02);
}

TEST_F(DriftCorrectorTest, FollowsARampOfDrift) {
  DriftCorrector corrector(view_.intrinsics(), landmarks_, CompensatorOptions{});
  double worstLateDeg = 0;
  for (int f = 0; f < 100; ++f) {
    const double driftDeg = 0.004 * f;  // 0.4 deg over the run: far faster than a FOG drifts
    const Mat3 truth = truthAt(f);
    const EulerZXY e = toEuler(truth);
    corrector.processFrame(f, view_.render(truth),
                           fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + driftDeg));
    if (f >= 20)
      worstLateDeg = std::max(worstLateDeg, std::abs(corrector.correction().azimuthDeg + driftDeg));
  }
  // It lags the ramp by at most about one frame's worth of drift.
  EXPECT_LT(worstLateDeg, 0.02);
}

TEST_F(DriftCorrectorTest, SignOfEq1HoldsForAnyRoll) {
  for (double roll : {-30.0, 0.0, 30.0}) {
    DriftCorrector corrector(view_.intrinsics(), landmarks_, CompensatorOptions{});
    for (int f = 0; f < 30; ++f) {
      const Mat3 truth = truthAt(f, roll);
      const EulerZXY e = toEuler(truth);
      corrector.processFrame(f, view_.render(truth),
                             fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg - 0.25));
    }
    EXPECT_NEAR(corrector.correction().azimuthDeg, 0.25, 0.02) << "roll " << roll;
  }
}

TEST_F(DriftCorrectorTest, OccludedLandmarkIsRejectedNotAveragedIn) {
  DriftCorrector corrector(view_.intrinsics(), landmarks_, CompensatorOptions{});
  const double driftDeg = 0.2;
  int occludedId = -1;
  for (int f = 0; f < 40; ++f) {
    const Mat3 truth = truthAt(f);
    cv::Mat frame = view_.render(truth);
    // Cover the first landmark in view with a flat patch (a passer-by's coat).
    for (const Landmark& lm : landmarks_) {
      const Projection p = camera_.project(truth * lm.directionC0);
      if (!camera_.isInside(p.pixel, 40)) continue;
      if (occludedId < 0) occludedId = lm.id;
      if (lm.id != occludedId) continue;
      cv::rectangle(frame, cv::Rect(int(p.pixel.x()) - 30, int(p.pixel.y()) - 30, 60, 60),
                    cv::Scalar(90), cv::FILLED);
    }
    const EulerZXY e = toEuler(truth);
    const FrameResult r =
        corrector.processFrame(f, frame, fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + driftDeg));
    for (const LandmarkObservation& o : r.landmarks) {
      if (o.id == occludedId && o.visible) {
        EXPECT_FALSE(o.reliable) << "frame " << f << " similarity " << o.match.similarity;
        EXPECT_FALSE(o.used);
      }
    }
  }
  ASSERT_GE(occludedId, 0);
  EXPECT_NEAR(corrector.correction().azimuthDeg, -driftDeg, 0.02);
}

TEST_F(DriftCorrectorTest, ZnccMatchesThroughBrightnessChange) {
  CompensatorOptions options;
  options.match.score = MatchScore::kZncc;
  options.match.minSimilarity = 0.8;
  for (double gain : {0.6, 1.4}) {
    DriftCorrector corrector(view_.intrinsics(), landmarks_, options);
    int reliable = 0, visible = 0;
    for (int f = 0; f < 30; ++f) {
      const Mat3 truth = truthAt(f);
      cv::Mat frame;
      view_.render(truth).convertTo(frame, CV_8U, gain);
      const EulerZXY e = toEuler(truth);
      const FrameResult r =
          corrector.processFrame(f, frame, fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + 0.2));
      reliable += r.reliable;
      visible += r.visible;
    }
    EXPECT_GT(reliable, 0.8 * visible) << "gain " << gain;
    EXPECT_NEAR(corrector.correction().azimuthDeg, -0.2, 0.02) << "gain " << gain;
  }
}

TEST_F(DriftCorrectorTest, FullModeRecoversPitchAndRollOffsets) {
  CompensatorOptions options;
  options.mode = CorrectionMode::kFull;
  DriftCorrector corrector(view_.intrinsics(), landmarks_, options);
  for (int f = 0; f < 90; ++f) {
    const Mat3 truth = truthAt(f);
    const EulerZXY e = toEuler(truth);
    corrector.processFrame(f, view_.render(truth),
                           fromEuler(e.rollDeg + 0.5, e.pitchDeg + 0.5, e.azimuthDeg + 0.2));
  }
  EXPECT_NEAR(corrector.correction().azimuthDeg, -0.2, 0.02);
  EXPECT_NEAR(corrector.correction().pitchDeg, -0.5, 0.02);
  EXPECT_NEAR(corrector.correction().rollDeg, -0.5, 0.05);
}

// Frame times at 30 fps: the full-mode filter lets the offsets wander with time.
int64_t frameTimeNs(int frame) { return frame * int64_t{33'333'333}; }

// One landmark in view of a head that holds still, the sensor off in all three angles: with
// the template's in-plane rotation measured, the one landmark recovers roll too; without it
// roll is not observed (a head that turns would reveal it slowly, through the landmark's
// path across the view).
TEST_F(DriftCorrectorTest, FullModeRecoversRollFromOneLandmark) {
  const Mat3 captured = fromEuler(0, 0, 30.0);
  const std::vector<Landmark> one = test::pickLandmarks(view_, captured, 1);
  ASSERT_EQ(one.size(), 1u);
  auto run = [&](bool landmarkRoll) {
    CompensatorOptions options;
    options.mode = CorrectionMode::kFull;
    options.landmarkRoll = landmarkRoll;
    DriftCorrector corrector(view_.intrinsics(), one, options);
    int rollObserved = 0;
    const Mat3 truth = fromEuler(0.3, 1.5, 28.0);
    const cv::Mat frame = view_.render(truth);
    const EulerZXY e = toEuler(truth);
    for (int f = 0; f < 90; ++f) {
      const FrameResult r = corrector.processFrame(
          frameTimeNs(f), frame, fromEuler(e.rollDeg + 0.6, e.pitchDeg + 0.2, e.azimuthDeg + 0.2));
      EXPECT_EQ(r.used, 1) << f;
      rollObserved += r.landmarks[0].rollObserved;
    }
    EXPECT_EQ(rollObserved, landmarkRoll ? 90 : 0);
    return corrector.correction();
  };
  const DriftCorrection withRoll = run(true);
  EXPECT_NEAR(withRoll.rollDeg, -0.6, 0.05);
  EXPECT_NEAR(withRoll.pitchDeg, -0.2, 0.03);
  EXPECT_NEAR(withRoll.azimuthDeg, -0.2, 0.03);
  const DriftCorrection without = run(false);
  EXPECT_GT(std::abs(without.rollDeg + 0.6), 0.3);
}

// A roll that drifts while a single landmark is in view (the sensor's tilt error) is followed.
TEST_F(DriftCorrectorTest, OneLandmarkFollowsARollRamp) {
  const std::vector<Landmark> one = test::pickLandmarks(view_, fromEuler(0, 0, 30.0), 1);
  ASSERT_EQ(one.size(), 1u);
  CompensatorOptions options;
  options.mode = CorrectionMode::kFull;
  options.landmarkRoll = true;
  DriftCorrector corrector(view_.intrinsics(), one, options);
  double worstLateDeg = 0;
  for (int f = 0; f < 150; ++f) {
    const double rollErrorDeg = 0.005 * f;  // 0.75 deg over 5 s: faster than either profile
    const Mat3 truth = fromEuler(-1.0, 1.0, 30.0 + 0.02 * f);
    const EulerZXY e = toEuler(truth);
    corrector.processFrame(frameTimeNs(f), view_.render(truth),
                           fromEuler(e.rollDeg + rollErrorDeg, e.pitchDeg, e.azimuthDeg));
    if (f >= 60)
      worstLateDeg =
          std::max(worstLateDeg, std::abs(corrector.correction().rollDeg + rollErrorDeg));
  }
  EXPECT_LT(worstLateDeg, 0.1);
}

// Paper mode is eqs. (1)-(3) whatever landmarkRoll says: the same corrections, frame by frame.
TEST_F(DriftCorrectorTest, PaperModeIgnoresLandmarkRoll) {
  CompensatorOptions on, off;
  on.landmarkRoll = true;
  ASSERT_EQ(on.mode, CorrectionMode::kPaper);
  DriftCorrector a(view_.intrinsics(), landmarks_, on), b(view_.intrinsics(), landmarks_, off);
  for (int f = 0; f < 40; ++f) {
    const Mat3 truth = truthAt(f, 0.5);
    const EulerZXY e = toEuler(truth);
    const cv::Mat frame = view_.render(truth);
    const Mat3 sensor = fromEuler(e.rollDeg + 0.4, e.pitchDeg, e.azimuthDeg + 0.2);
    const FrameResult ra = a.processFrame(f, frame, sensor), rb = b.processFrame(f, frame, sensor);
    for (const LandmarkObservation& o : ra.landmarks) EXPECT_FALSE(o.rollObserved);
    ASSERT_EQ(ra.after.azimuthDeg, rb.after.azimuthDeg) << f;
    EXPECT_EQ(ra.after.rollDeg, 0.0);
  }
}

TEST_F(DriftCorrectorTest, ReacquiresFromThreeDegrees) {
  DriftCorrector corrector(view_.intrinsics(), landmarks_, CompensatorOptions{});
  int recoveredAt = -1;
  for (int f = 0; f < 30; ++f) {  // one second at 30 fps
    const Mat3 truth = truthAt(f);
    const EulerZXY e = toEuler(truth);
    corrector.processFrame(f, view_.render(truth),
                           fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + 3.0));
    if (recoveredAt < 0 && std::abs(corrector.correction().azimuthDeg + 3.0) < 0.02)
      recoveredAt = f;
  }
  EXPECT_GE(recoveredAt, 0) << "still off by " << corrector.correction().azimuthDeg + 3.0;
  EXPECT_NEAR(corrector.correction().azimuthDeg, -3.0, 0.02);
}

TEST_F(DriftCorrectorTest, NoUpdateWithoutEnoughLandmarks) {
  CompensatorOptions options;
  options.minReliable = 2;
  std::vector<Landmark> one(landmarks_.begin(), landmarks_.begin() + 1);
  DriftCorrector corrector(view_.intrinsics(), one, options);
  for (int f = 0; f < 10; ++f) {
    const Mat3 truth = truthAt(f);
    const EulerZXY e = toEuler(truth);
    const FrameResult r = corrector.processFrame(
        f, view_.render(truth), fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + 0.2));
    EXPECT_FALSE(r.updated);
  }
  EXPECT_EQ(corrector.correction().azimuthDeg, 0.0);
}

// Past the landmarks (captured around azimuth 0..60) the head turns on to 150 while the
// sensor's pitch error grows by 0.5 deg and its azimuth runs 1 % fast: with the visual gyro
// the correction follows the camera's own rotation; without, it holds the last update's.
TEST_F(DriftCorrectorTest, VisualGyroCarriesTheCorrectionPastTheLandmarks) {
  auto run = [&](bool visualGyro) {
    CompensatorOptions options;
    options.mode = CorrectionMode::kFull;
    options.visualGyro = visualGyro;
    DriftCorrector corrector(view_.intrinsics(), landmarks_, options);
    double worstBeyondDeg = 0;
    int bridged = 0;
    for (int f = 0; f < 120; ++f) {
      const double azimuthDeg = 20.0 + 1.2 * f;  // 20 .. 163
      const Mat3 truth = fromEuler(0.3, 2.0, azimuthDeg);
      const double pitchErrorDeg = f < 30 ? 0.0 : 0.5 * (f - 30) / 90.0;
      const Mat3 sensor = fromEuler(0.3, 2.0 + pitchErrorDeg, 20.0 + 1.01 * (azimuthDeg - 20.0));
      const FrameResult r = corrector.processFrame(f * 33'333'333LL, view_.render(truth), sensor);
      bridged += r.visualRotation;
      if (azimuthDeg > 100 && r.visible == 0)
        worstBeyondDeg =
            std::max(worstBeyondDeg, rotationAngleDeg(corrector.correction().apply(sensor), truth));
    }
    return std::make_pair(worstBeyondDeg, bridged);
  };
  const auto [withDeg, withBridged] = run(true);
  const auto [withoutDeg, withoutBridged] = run(false);
  EXPECT_GT(withBridged, 40);
  EXPECT_EQ(withoutBridged, 0);
  EXPECT_LT(withDeg, 0.08) << "without: " << withoutDeg;  // 1 px; measured 0.047
  EXPECT_GT(withoutDeg, 0.2) << "with: " << withDeg;      // measured 0.28
}

// An injected correction (the tool's "inject drift") stays until a landmark pulls it back:
// the visual gyro's chain does not undo it, even where no landmark is in view.
TEST_F(DriftCorrectorTest, InjectedCorrectionIsNotUndoneByTheVisualGyro) {
  CompensatorOptions options;
  options.mode = CorrectionMode::kFull;
  DriftCorrector corrector(view_.intrinsics(), landmarks_, options);
  auto frameAt = [&](int f) {
    const Mat3 truth = fromEuler(0.0, 1.0, 150.0 + 0.5 * f);  // no landmark in view
    return corrector.processFrame(f * 33'333'333LL, view_.render(truth), truth);
  };
  for (int f = 0; f < 5; ++f) EXPECT_EQ(frameAt(f).visible, 0);
  DriftCorrection injected = corrector.correction();
  injected.azimuthDeg += 0.3;
  corrector.setCorrection(injected);
  for (int f = 5; f < 10; ++f) frameAt(f);
  EXPECT_NEAR(corrector.correction().azimuthDeg, injected.azimuthDeg, 0.01);
}

TEST(CompensatorOptions, CheckNamesTheProblem) {
  CompensatorOptions o;
  EXPECT_TRUE(o.check().empty());
  o.minReliable = 0;
  EXPECT_NE(o.check().find("minReliable"), std::string::npos);
  o = CompensatorOptions{};
  o.searchHalfWidthPx = 0;
  EXPECT_NE(o.check().find("search window"), std::string::npos);
  o = CompensatorOptions{};
  o.landmarkRollSigmaDeg = 0;
  EXPECT_NE(o.check().find("landmarkRollSigmaDeg"), std::string::npos);
}

}  // namespace
}  // namespace vantage
