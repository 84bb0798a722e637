#include "core/vision/landmark.h"

#include <gtest/gtest.h>

#include "tests/core/scene_fixture.h"
#include "tests/core/test_random.h"

namespace vantage {
namespace {

TEST(Landmark, DirectionFromPixelReprojectsAtAnyOrientation) {
  const PinholeCamera camera(CameraIntrinsics::paperCamera());
  test::Random r(31);
  for (int i = 0; i < 2000; ++i) {
    const Mat3 R = fromEuler(r.uniform(-30, 30), r.uniform(-40, 40), r.uniform(-180, 180));
    const Vec2 px(r.uniform(0, 639), r.uniform(0, 479));
    const Vec3 d = landmarkDirection(camera, px, R);
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    // The same orientation sees it at the same pixel...
    EXPECT_LT((camera.project(R * d).pixel - px).norm(), 1e-9);
    // ...and a camera turned further left by 5 deg sees it further right.
    const EulerZXY e = toEuler(R);
    const Projection left = camera.project(fromEuler(0, 0, e.azimuthDeg + 5) * d);
    const Projection straight = camera.project(fromEuler(0, 0, e.azimuthDeg) * d);
    if (left.inImage() && straight.inImage()) {
      EXPECT_GT(left.pixel.x(), straight.pixel.x());
    }
  }
}

TEST(Landmark, TangentFrameIsOrthonormalAndImageLike) {
  const auto f = TangentFrame::of(Vec3(0, 0, -1));
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->right.isApprox(Vec3(1, 0, 0)));
  EXPECT_TRUE(f->down.isApprox(Vec3(0, -1, 0)));
  EXPECT_FALSE(TangentFrame::of(Vec3(0, 1, 0)));
  EXPECT_FALSE(TangentFrame::of(Vec3(0.05, -1, 0)));
  EXPECT_FALSE(TangentFrame::of(Vec3(NAN, 0, -1)));
}

TEST(Landmark, PatchAxesAreTheRollRotationAtTheImageCentre) {
  const PinholeCamera camera(CameraIntrinsics::paperCamera());
  for (double roll : {-30.0, 0.0, 30.0}) {
    const Mat3 R = fromEuler(roll, 0, 20);
    const Vec3 d = landmarkDirection(camera, Vec2(319.5, 239.5), R);
    const PatchGeometry g = patchGeometry(camera, *TangentFrame::of(d), R);
    ASSERT_TRUE(g.valid);
    // Eq. (1) in our image axes: u runs along (cos r, sin r) for a camera rolled by r...
    const double c = std::cos(degToRad(roll)), s = std::sin(degToRad(roll));
    // (times fx / f and fy / f: the paper's camera has slightly non-square pixels).
    const double f = patchFocalPx(camera.intrinsics());
    const double sx = camera.intrinsics().fx / f, sy = camera.intrinsics().fy / f;
    EXPECT_NEAR(g.axes(0, 0), c * sx, 1e-4) << roll;
    EXPECT_NEAR(g.axes(1, 0), s * sy, 1e-4) << roll;
    // ...and v along (-sin r, cos r).
    EXPECT_NEAR(g.axes(0, 1), -s * sx, 1e-4) << roll;
    EXPECT_NEAR(g.axes(1, 1), c * sy, 1e-4) << roll;
  }
}

TEST(Landmark, TemplateMatchesAcrossTheView) {
  // A template captured at the centre of one view matches where the landmark sits near the
  // edge of another, rolled view: the tangent-plane sampling removes roll and perspective.
  const PanoramaCamera view(test::cityPanorama(), CameraIntrinsics::paperCamera());
  const PinholeCamera camera(view.intrinsics());
  const auto landmarks = test::pickLandmarks(view, fromEuler(0, 0, 10), 6);
  ASSERT_GE(landmarks.size(), 4u);
  // The same spot seen turned 14 deg right (landmarks move ~180 px left), looking 4 deg
  // up, rolled 20 deg: rotation, perspective stretch and a new image position at once.
  const Mat3 best = fromEuler(20, 4, 10 - 14);
  const cv::Mat frame = view.render(best);
  int matched = 0;
  for (const Landmark& lm : landmarks) {
    cv::Mat target;
    const auto tangent = *TangentFrame::of(lm.directionC0);
    if (!sampleLandmarkPatch(frame, camera, tangent, best,
                             cv::Size(lm.tmpl.cols + 10, lm.tmpl.rows + 6), target))
      continue;  // out of this view
    const MatchResult m = matchTemplate(target, lm.tmpl, MatchOptions{});
    EXPECT_TRUE(m.reliable) << lm.id << " similarity " << m.similarity;
    EXPECT_LT(m.offsetPx.norm(), 0.25) << lm.id;
    ++matched;
  }
  EXPECT_GE(matched, 3);
}

TEST(Landmark, CaptureRefusesWhatCannotWork) {
  const PanoramaCamera view(test::cityPanorama(), CameraIntrinsics::paperCamera());
  const PinholeCamera camera(view.intrinsics());
  const Mat3 R = fromEuler(0, 0, 10);
  const cv::Mat frame = view.render(R);
  std::string why;
  EXPECT_FALSE(captureLandmark(frame, camera, R, landmarkDirection(camera, Vec2(10, 240), R),
                               CaptureOptions{}, &why));
  EXPECT_NE(why.find("fit"), std::string::npos);
  EXPECT_FALSE(captureLandmark(frame, camera, R, Vec3(0, 1, 0), CaptureOptions{}, &why));
  EXPECT_NE(why.find("straight up"), std::string::npos);
  const auto lm = captureLandmark(frame, camera, R, landmarkDirection(camera, Vec2(320, 240), R),
                                  CaptureOptions{}, &why);
  ASSERT_TRUE(lm);
  EXPECT_EQ(lm->tmpl.size(), cv::Size(50, 50));
  EXPECT_EQ(lm->tmpl.type(), CV_8UC1);
}

}  // namespace
}  // namespace vantage
