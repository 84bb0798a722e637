#include "core/vision/landmark.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/vision/landmark_selector.h"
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

// A facade of identical windows: one random tile repeated every periodPx, or (periodPx 0) a
// random texture that never repeats. 640 x 480, the paper camera's frame.
cv::Mat facade(int periodPx, uint64_t seed) {
  cv::RNG rng(seed);
  const int tilePx = periodPx > 0 ? periodPx : 640;
  cv::Mat tile(tilePx, tilePx, CV_8UC1);
  rng.fill(tile, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(tile, tile, cv::Size(0, 0), 1.5);
  cv::Mat frame(480, 640, CV_8UC1);
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x)
      frame.at<uint8_t>(y, x) = tile.at<uint8_t>(y % tilePx, x % tilePx);
  return frame;
}

TEST(Landmark, UniquenessSeesAWindowGridOverTheReacquisitionRange) {
  // Windows every 36 px: beyond the +-16 px the search-window measure looks at, inside the
  // runtime's +-50 px re-acquisition range.
  const PinholeCamera camera(CameraIntrinsics::paperCamera());
  const Mat3 R = Mat3::Identity();
  const Vec3 d = landmarkDirection(camera, Vec2(320, 240), R);
  CaptureOptions options;
  for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
    SCOPED_TRACE(score == MatchScore::kSsd ? "ssd" : "zncc");
    options.score = score;
    const auto grid = captureLandmark(facade(36, 5), camera, R, d, options);
    ASSERT_TRUE(grid);
    EXPECT_FALSE(grid->quality.weakTexture);
    EXPECT_GT(grid->quality.uniqueness, 0.3);  // the search window alone sees no copy
    EXPECT_LT(grid->quality.reacquisitionUniqueness, 0.1);
    EXPECT_TRUE(grid->quality.weakUniqueness);

    const auto random = captureLandmark(facade(0, 5), camera, R, d, options);
    ASSERT_TRUE(random);
    EXPECT_GT(random->quality.reacquisitionUniqueness, score == MatchScore::kSsd ? 0.6 : 0.3);
    EXPECT_FALSE(random->quality.weakUniqueness);

    // Not judged: as before the re-acquisition range was looked at.
    CaptureOptions nearOnly = options;
    nearOnly.reacquireHalfRangePx = 0;
    const auto unjudged = captureLandmark(facade(36, 5), camera, R, d, nearOnly);
    ASSERT_TRUE(unjudged);
    EXPECT_EQ(unjudged->quality.reacquisitionUniqueness, 1.0);
    EXPECT_FALSE(unjudged->quality.weakUniqueness);
  }
}

TEST(Landmark, ReacquisitionRangeShrinksToWhatFitsNearTheBorder) {
  // 70 px from the left border: +-50 px does not fit beside a 50 px template, +-40 does and
  // sees the windows 24 px apart (the search window's +-16 does not).
  const PinholeCamera camera(CameraIntrinsics::paperCamera());
  const Mat3 R = Mat3::Identity();
  const auto lm = captureLandmark(facade(24, 7), camera, R,
                                  landmarkDirection(camera, Vec2(70, 240), R), CaptureOptions{});
  ASSERT_TRUE(lm);
  EXPECT_LT(lm->quality.reacquisitionUniqueness, 0.1);
  EXPECT_TRUE(lm->quality.weakUniqueness);
}

TEST(LandmarkSelector, PassesOverAWindowGrid) {
  // Every corner of the grid has a copy 36 px away: none is offered once the re-acquisition
  // range is judged; judged over the search window only, the grid's corners were offered.
  const PinholeCamera camera(CameraIntrinsics::paperCamera());
  LandmarkSelectorOptions options;
  const cv::Mat grid = facade(36, 11);
  EXPECT_TRUE(findLandmarkCandidates(grid, camera, Mat3::Identity(), 0, options).empty());
  options.capture.reacquireHalfRangePx = 0;
  EXPECT_FALSE(findLandmarkCandidates(grid, camera, Mat3::Identity(), 0, options).empty());
  // A texture that never repeats still offers candidates.
  options.capture.reacquireHalfRangePx = 50;
  EXPECT_FALSE(findLandmarkCandidates(facade(0, 11), camera, Mat3::Identity(), 0, options).empty());
}

}  // namespace
}  // namespace vantage
