#include "core/vision/visual_gyro.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tests/core/scene_fixture.h"

namespace vantage {
namespace {

class VisualGyroTest : public ::testing::Test {
 protected:
  VisualGyroTest() : view_(test::cityPanorama(), CameraIntrinsics::paperCamera()) {}
  PanoramaCamera view_;
};

// Frames rendered along a head turn with pitch and roll: each step's rotation comes back,
// and chained over the turn the orientation stays within a fraction of a pixel.
TEST_F(VisualGyroTest, RecoversEachStepAndTheChain) {
  VisualGyro gyro(view_.intrinsics());
  auto truthAt = [](int k) {
    return fromEuler(0.8 * std::sin(0.11 * k), 3.0 * std::sin(0.07 * k), 20.0 + 1.5 * k);
  };
  EXPECT_FALSE(gyro.track(view_.render(truthAt(0))));  // nothing to compare with yet
  Mat3 chained = truthAt(0);
  double worstStepDeg = 0;
  for (int k = 1; k <= 60; ++k) {
    const std::optional<VisualRotation> r = gyro.track(view_.render(truthAt(k)));
    ASSERT_TRUE(r) << "frame " << k;
    EXPECT_GE(r->inliers, 30) << "frame " << k;
    const Mat3 step = truthAt(k) * truthAt(k - 1).transpose();
    worstStepDeg = std::max(worstStepDeg, rotationAngleDeg(r->R_currentPrevious, step));
    EXPECT_GT(r->sigmaDeg, 0.0);
    chained = r->R_currentPrevious * chained;
  }
  EXPECT_LT(worstStepDeg, 0.01);  // 0.12 px at the paper camera's 670 px focal length
  // 90 deg of turn: 0.1 deg is 1.2 px.
  EXPECT_LT(rotationAngleDeg(chained, truthAt(60)), 0.1);
}

TEST_F(VisualGyroTest, IgnoresAMovingBlob) {
  VisualGyro gyro(view_.intrinsics());
  const Mat3 a = fromEuler(0, 1, 40), b = fromEuler(0.2, 1.1, 40.6);
  cv::Mat first = view_.render(a), second = view_.render(b);
  // A textured passer-by moving 12 px left over a third of the view.
  cv::Mat blob(160, 120, CV_8UC1);
  cv::randu(blob, 0, 255);
  cv::GaussianBlur(blob, blob, cv::Size(5, 5), 1.5);
  blob.copyTo(first(cv::Rect(300, 200, 120, 160)));
  blob.copyTo(second(cv::Rect(288, 200, 120, 160)));
  gyro.track(first);
  const std::optional<VisualRotation> r = gyro.track(second);
  ASSERT_TRUE(r);
  EXPECT_LT(rotationAngleDeg(r->R_currentPrevious, b * a.transpose()), 0.01);
  EXPECT_LT(r->inliers, r->tracked);
}

TEST_F(VisualGyroTest, NoRotationWithoutTexture) {
  VisualGyro gyro(view_.intrinsics());
  const cv::Mat sky(480, 640, CV_8UC1, cv::Scalar(180));
  gyro.track(sky);
  EXPECT_FALSE(gyro.track(sky));
  // Nor for an image of the wrong size, which also forgets the previous one.
  gyro.track(view_.render(fromEuler(0, 0, 10)));
  EXPECT_FALSE(gyro.track(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))));
  EXPECT_FALSE(gyro.track(view_.render(fromEuler(0, 0, 10.5))));
  EXPECT_TRUE(gyro.track(view_.render(fromEuler(0, 0, 11))));
}

TEST_F(VisualGyroTest, RememberStartsFreshTracks) {
  VisualGyro gyro(view_.intrinsics());
  const Mat3 a = fromEuler(0, 0, 100), b = fromEuler(0, 0.5, 101);
  gyro.track(view_.render(fromEuler(0, 0, 0)));
  gyro.remember(view_.render(a));  // a frame far away from the last: no tracks carried over
  const std::optional<VisualRotation> r = gyro.track(view_.render(b));
  ASSERT_TRUE(r);
  EXPECT_LT(rotationAngleDeg(r->R_currentPrevious, b * a.transpose()), 0.01);
}

TEST(VisualGyroOptions, CheckNamesTheProblem) {
  VisualGyroOptions o;
  EXPECT_EQ(o.check(), "");
  o.windowPx = 16;
  EXPECT_NE(o.check().find("windowPx"), std::string::npos);
  EXPECT_THROW(VisualGyro(CameraIntrinsics::paperCamera(), o), std::invalid_argument);
  o = {};
  o.minInliers = 1;
  EXPECT_NE(o.check().find("minInliers"), std::string::npos);
}

}  // namespace
}  // namespace vantage
