// Each state a landmark can end a frame in, produced by the corrector on rendered frames,
// and said in words with its numbers: the reasons the verification table shows.
#include "core/runtime/observation_reason.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "tests/core/scene_fixture.h"

namespace vantage {
namespace {

using ::testing::HasSubstr;

class ObservationReason : public ::testing::Test {
 protected:
  ObservationReason() : view_(test::cityPanorama(), CameraIntrinsics::paperCamera()) {
    for (double az : {0.0, 30.0, 60.0}) {
      auto picked =
          test::pickLandmarks(view_, fromEuler(0, 0, az), 4, static_cast<int>(landmarks_.size()));
      landmarks_.insert(landmarks_.end(), picked.begin(), picked.end());
    }
  }
  // The sensor reading the truth with an azimuth error.
  static Mat3 sensorFor(const Mat3& truth, double azimuthErrorDeg) {
    const EulerZXY e = toEuler(truth);
    return fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg + azimuthErrorDeg);
  }
  FrameResult frame(DriftCorrector& c, int64_t tNs, const Mat3& truth, double errorDeg) {
    return c.processFrame(tNs, view_.render(truth), sensorFor(truth, errorDeg));
  }
  static int count(const FrameResult& r, ObservationState s) {
    int n = 0;
    for (const LandmarkObservation& o : r.landmarks) n += o.state == s;
    return n;
  }
  static const LandmarkObservation* first(const FrameResult& r, ObservationState s) {
    for (const LandmarkObservation& o : r.landmarks)
      if (o.state == s) return &o;
    return nullptr;
  }
  PanoramaCamera view_;
  std::vector<Landmark> landmarks_;
  const Mat3 truth_ = fromEuler(0, 0, 10);  // sees the landmarks at 0 and 30, not 60
};

TEST_F(ObservationReason, UsedAndOutOfView) {
  CompensatorOptions options;
  DriftCorrector c(view_.intrinsics(), landmarks_, options);
  const FrameResult r = frame(c, 0, truth_, 0.1);
  ASSERT_TRUE(r.updated);
  EXPECT_EQ(count(r, ObservationState::kUsed), r.used);
  EXPECT_GE(count(r, ObservationState::kOutOfView), 4);  // the four around azimuth 60
  for (const LandmarkObservation& o : r.landmarks)
    EXPECT_EQ(o.state == ObservationState::kOutOfView, !o.visible) << o.id;
  EXPECT_THAT(observationReason(*first(r, ObservationState::kUsed), options),
              HasSubstr("used (residual "));
  EXPECT_EQ(observationReason(*first(r, ObservationState::kOutOfView), options),
            "out of view (its search window does not fit inside the image)");
  EXPECT_EQ(searchWindowAdvice(r, options), "");
}

TEST_F(ObservationReason, BelowTheThresholdSaysByHowMuch) {
  CompensatorOptions options;
  DriftCorrector c(view_.intrinsics(), landmarks_, options);
  cv::Mat image = view_.render(truth_);
  image.setTo(cv::Scalar(90));  // everything covered: nothing like the templates
  const FrameResult r = c.processFrame(0, image, sensorFor(truth_, 0.0));
  const LandmarkObservation* o = first(r, ObservationState::kBelowThreshold);
  ASSERT_NE(o, nullptr);
  EXPECT_LT(o->match.similarity, options.match.minSimilarity);
  const std::string why = observationReason(*o, options);
  EXPECT_THAT(why, HasSubstr("below the threshold"));
  char by[32];
  std::snprintf(by, sizeof by, "(by %.3f)", options.match.minSimilarity - o->match.similarity);
  EXPECT_THAT(why, HasSubstr(by));
}

TEST_F(ObservationReason, AnErrorLargerThanTheWindowPutsPeaksOnItsBorder) {
  CompensatorOptions options;
  DriftCorrector c(view_.intrinsics(), landmarks_, options);
  // 0.6 deg is ~8 px at this focal length, beyond the +-5 px window.
  const FrameResult r = frame(c, 0, truth_, 0.6);
  const LandmarkObservation* o = first(r, ObservationState::kOnWindowBorder);
  ASSERT_NE(o, nullptr);
  EXPECT_TRUE(o->match.onBorder);
  EXPECT_THAT(observationReason(*o, options),
              HasSubstr("peak on the border of the +-5 x +-3 px search window"));
  EXPECT_THAT(searchWindowAdvice(r, options),
              HasSubstr("re-acquisition (+-50 px) starts after 10 frames without an update"));
}

TEST_F(ObservationReason, ALandmarkThatDisagreesIsAnOutlier) {
  // One landmark in view stored 0.3 deg away from where it is: it matches well, in the
  // wrong place.
  CompensatorOptions options;
  size_t i = 0;
  {
    DriftCorrector plain(view_.intrinsics(), landmarks_, options);
    const FrameResult r = frame(plain, 0, truth_, 0.0);
    while (i < r.landmarks.size() && r.landmarks[i].state != ObservationState::kUsed) ++i;
    ASSERT_LT(i, r.landmarks.size());
  }
  std::vector<Landmark> moved = landmarks_;
  moved[i].directionC0 = (fromEuler(0, 0, 0.3) * moved[i].directionC0).normalized();
  DriftCorrector c(view_.intrinsics(), moved, options);
  const FrameResult r = frame(c, 0, truth_, 0.0);
  const LandmarkObservation& o = r.landmarks[i];
  ASSERT_EQ(o.state, ObservationState::kOutlier) << observationReason(o, options);
  EXPECT_NEAR(std::abs(o.outlierOffDeg), 0.3, 0.05);
  EXPECT_THAT(observationReason(o, options), HasSubstr("deg from the other landmarks' median"));
  EXPECT_TRUE(r.updated);
}

TEST_F(ObservationReason, AStepBeyondTheLimitIsARejectedJump) {
  CompensatorOptions options;
  options.maxStepDeg = 0.2;
  DriftCorrector c(view_.intrinsics(), landmarks_, options);
  const FrameResult r = frame(c, 0, truth_, 0.3);  // asks for a -0.3 deg step
  EXPECT_FALSE(r.updated);
  const LandmarkObservation* o = first(r, ObservationState::kRejectedJump);
  ASSERT_NE(o, nullptr);
  EXPECT_NEAR(o->jumpStepDeg, -0.3, 0.05);
  EXPECT_THAT(observationReason(*o, options), HasSubstr("more than 0.200"));
}

TEST_F(ObservationReason, FullModeGatesAJumpAgainstItsPrediction) {
  CompensatorOptions options;
  options.mode = CorrectionMode::kFull;
  options.sensorNoiseDeg = 0.003;  // a fibre-optic gyro's: a reading cannot jump 0.3 deg
  // The visual gyro would see the camera hold still while the sensor jumps, and move the
  // prediction with the jump (drift_corrector_test.cpp).
  options.visualGyro = false;
  std::vector<Landmark> one(landmarks_.begin(), landmarks_.begin() + 1);
  DriftCorrector c(view_.intrinsics(), one, options);
  // Frames 1 ms apart: the offsets may wander by ~0.01 deg between them.
  for (int f = 0; f < 20; ++f) frame(c, f * 1'000'000, truth_, 0.1);  // settles on -0.1
  // The error jumps by 0.3 deg within one frame: far outside what the filter allows.
  const FrameResult r = frame(c, 20 * 1'000'000, truth_, 0.4);
  ASSERT_EQ(r.landmarks[0].state, ObservationState::kRejectedJump)
      << observationReason(r.landmarks[0], options);
  EXPECT_GT(r.landmarks[0].innovationSigma, options.innovationGateSigma);
  EXPECT_THAT(observationReason(r.landmarks[0], options), HasSubstr("sigma from the prediction"));
}

TEST_F(ObservationReason, TooFewAgreeingGivesNoUpdate) {
  CompensatorOptions options;
  options.minReliable = 2;
  std::vector<Landmark> one(landmarks_.begin(), landmarks_.begin() + 1);
  DriftCorrector c(view_.intrinsics(), one, options);
  const FrameResult r = frame(c, 0, truth_, 0.1);
  EXPECT_FALSE(r.updated);
  ASSERT_EQ(r.landmarks[0].state, ObservationState::kTooFew);
  EXPECT_EQ(observationReason(r.landmarks[0], options),
            "matched, but fewer than 2 landmark(s) agree: no update");
}

}  // namespace
}  // namespace vantage
