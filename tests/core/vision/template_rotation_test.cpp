#include "core/vision/template_rotation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>

#include "core/vision/landmark.h"
#include "core/vision/template_matcher.h"
#include "tests/core/scene_fixture.h"
#include "tests/core/test_random.h"

namespace vantage {
namespace {

const cv::Size kTemplateSize(50, 50);  // the paper's N = 50

// Smoothed seeded noise: a texture like rock or foliage at a distance.
cv::Mat texturedImage(cv::Size size, unsigned seed, double sigmaPx) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  cv::Mat1f f(size);
  for (float& v : f) v = noise(rng);
  cv::GaussianBlur(f, f, cv::Size(0, 0), sigmaPx);
  cv::Scalar m, s;
  cv::meanStdDev(f, m, s);
  cv::Mat out;
  f.convertTo(out, CV_8U, 25.0 / s[0], 115.0 - 25.0 * m[0] / s[0]);
  return out;
}

Eigen::Matrix2d rollAxes(double rollDeg) {
  const double c = std::cos(degToRad(rollDeg)), s = std::sin(degToRad(rollDeg));
  Eigen::Matrix2d axes;
  axes << c, -s, s, c;
  return axes;
}

// A template taken upright at `centre` of `image`, and a patch predicted at centre + shift
// with axes rotated by predictedRollDeg: template pixel q (image centre + q) lies at patch
// position R(-roll) q + R(-roll) (-shift), which the refinement must return.
struct TexturedView {
  cv::Mat image;
  Vec2 centre{160.0, 120.0};
  RotationTemplate tmpl;
};

TexturedView texturedView(unsigned seed) {
  TexturedView s;
  s.image = texturedImage(cv::Size(320, 240), seed, 1.5);
  cv::Mat t;
  EXPECT_TRUE(sampleRotatedPatch(s.image, s.centre, 0.0, kTemplateSize, t));
  s.tmpl = prepareRotationTemplate(t);
  EXPECT_TRUE(s.tmpl.valid);
  return s;
}

TEST(TemplateRotation, RecoversAKnownRotationAndShift) {
  test::Random rnd(11);
  for (int trial = 0; trial < 40; ++trial) {
    const TexturedView s = texturedView(100 + trial);
    const double rollDeg = rnd.uniform(-3.0, 3.0);
    const Vec2 shift(rnd.uniform(-3.0, 3.0), rnd.uniform(-2.0, 2.0));
    const Eigen::Matrix2d axes = rollAxes(rollDeg);
    const Vec2 truthOffset = rollAxes(-rollDeg) * (-shift);
    // Started where an integer search would leave it: within half a pixel.
    const Vec2 start(std::round(truthOffset.x()), std::round(truthOffset.y()));
    const RotationMatch m = refineMatchWithRotation(s.image, s.centre + shift, axes, s.tmpl, start);
    ASSERT_TRUE(m.converged()) << trial;
    EXPECT_NEAR(m.angleDeg, -rollDeg, 0.05) << trial;
    EXPECT_NEAR((m.offsetPx - truthOffset).norm(), 0.0, 0.03) << trial;
    EXPECT_LT(m.iterations, 10) << trial;
  }
}

TEST(TemplateRotation, NoiseGivesTheStatedSigma) {
  // With 2 grey levels of camera noise on the searched image the errors over many trials
  // match the fit's own 1-sigma within a factor of 2, and stay well under a tenth of a degree.
  test::Random rnd(3);
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 2.0f);
  const TexturedView s = texturedView(7);
  double sumSqDeg = 0.0, sumSigmaDeg = 0.0;
  const int trials = 60;
  for (int trial = 0; trial < trials; ++trial) {
    cv::Mat1f f;
    s.image.convertTo(f, CV_32F);
    for (float& v : f) v += noise(rng);
    cv::Mat noisy;
    f.convertTo(noisy, CV_8U);
    const double rollDeg = rnd.uniform(-2.0, 2.0);
    const RotationMatch m =
        refineMatchWithRotation(noisy, s.centre, rollAxes(rollDeg), s.tmpl, Vec2::Zero());
    ASSERT_TRUE(m.converged()) << trial;
    sumSqDeg += std::pow(m.angleDeg + rollDeg, 2);
    sumSigmaDeg += m.angleSigmaDeg;
  }
  const double rmsDeg = std::sqrt(sumSqDeg / trials), sigmaDeg = sumSigmaDeg / trials;
  EXPECT_LT(rmsDeg, 0.1);
  EXPECT_GT(rmsDeg, 0.5 * sigmaDeg);
  EXPECT_LT(rmsDeg, 2.0 * sigmaDeg);
}

TEST(TemplateRotation, ExposureChangeDoesNotMoveTheEstimate) {
  const TexturedView s = texturedView(21);
  const double rollDeg = 1.5;
  const RotationMatch ref =
      refineMatchWithRotation(s.image, s.centre, rollAxes(rollDeg), s.tmpl, Vec2::Zero());
  ASSERT_TRUE(ref.converged());
  for (double gain : {0.6, 1.4}) {
    cv::Mat bright;
    s.image.convertTo(bright, CV_8U, gain, 10.0);
    const RotationMatch m =
        refineMatchWithRotation(bright, s.centre, rollAxes(rollDeg), s.tmpl, Vec2::Zero());
    ASSERT_TRUE(m.converged()) << gain;
    EXPECT_NEAR(m.angleDeg, -rollDeg, 0.03) << gain;
  }
}

TEST(TemplateRotation, AgreesWithOpenCvEcc) {
  // cv::findTransformECC with a Euclidean motion on the same template and target.
  const TexturedView s = texturedView(31);
  const double rollDeg = 2.0;
  cv::Mat target;
  ASSERT_TRUE(sampleRotatedPatch(s.image, s.centre, rollDeg, kTemplateSize, target));
  cv::Mat t;
  ASSERT_TRUE(sampleRotatedPatch(s.image, s.centre, 0.0, kTemplateSize, t));
  cv::Mat warp = cv::Mat::eye(2, 3, CV_32F);
  cv::findTransformECC(t, target, warp, cv::MOTION_EUCLIDEAN,
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-6),
                       cv::noArray(), 1);
  // ECC's warp maps template coordinates to target coordinates about the top-left corner.
  const double eccDeg = radToDeg(std::atan2(warp.at<float>(1, 0), warp.at<float>(0, 0)));
  const RotationMatch m =
      refineMatchWithRotation(s.image, s.centre, rollAxes(rollDeg), s.tmpl, Vec2::Zero());
  ASSERT_TRUE(m.converged());
  EXPECT_NEAR(eccDeg, -rollDeg, 0.05);
  EXPECT_NEAR(m.angleDeg, eccDeg, 0.05);
}

TEST(TemplateRotation, RenderedViewGivesTheRotationOfThePatchAxes) {
  // Landmarks of the city panorama captured at one orientation, searched in views rendered
  // with more roll (and a little azimuth) than the prediction they are sampled at: the angle
  // is the rotation between the patch axes at the true orientation and those sampled with,
  // which the corrector fits (about the roll times the cosine of the landmark's angle from
  // the optical axis, plus the perspective of the patch's shift).
  const PanoramaCamera view(test::cityPanorama(), CameraIntrinsics::paperCamera());
  const PinholeCamera camera(view.intrinsics());
  const std::vector<Landmark> lms = test::pickLandmarks(view, fromEuler(0.0, 2.0, 20.0), 4);
  ASSERT_GE(lms.size(), 3u);
  const Mat3 pred = fromEuler(0.5, 1.0, 21.0);
  for (double rollDeg : {-1.5, -0.5, 0.5, 1.5}) {
    const Mat3 truth = fromEuler(0.5 + rollDeg, 1.0, 21.1);
    const cv::Mat frame = view.render(truth);
    for (const Landmark& lm : lms) {
      const TangentFrame tangent = *TangentFrame::of(lm.directionC0);
      const PatchGeometry g = patchGeometry(camera, tangent, pred);
      const Eigen::Matrix2d m = g.axes.inverse() * patchGeometry(camera, tangent, truth).axes;
      const double expectedDeg = radToDeg(std::atan2(m(1, 0) - m(0, 1), m(0, 0) + m(1, 1)));
      // Started where the corrector starts it: at the integer search's peak.
      cv::Mat target;
      ASSERT_TRUE(sampleAffinePatch(frame, g.centrePx, g.axes, cv::Size(70, 70), target));
      const MatchResult peak = matchTemplate(target, lm.tmpl, MatchOptions{});
      ASSERT_TRUE(peak.reliable) << lm.id;
      const RotationMatch r = refineMatchWithRotation(
          frame, g.centrePx, g.axes, prepareRotationTemplate(lm.tmpl), peak.offsetPx);
      ASSERT_TRUE(r.converged()) << lm.id;
      EXPECT_NEAR(r.angleDeg, expectedDeg, 0.08) << "landmark " << lm.id << " roll " << rollDeg;
      EXPECT_GT(std::abs(expectedDeg), 0.8 * std::abs(rollDeg)) << lm.id;
    }
  }
}

TEST(TemplateRotation, PortableKernelGivesTheSameFit) {
  // The AVX2 sums and the scalar ones differ only in the order of float additions.
  const TexturedView s = texturedView(61);
  const Eigen::Matrix2d axes = rollAxes(1.0);
  const RotationMatch simd = refineMatchWithRotation(s.image, s.centre, axes, s.tmpl, Vec2::Zero());
  detail::setSimdEnabled(false);
  const RotationMatch portable =
      refineMatchWithRotation(s.image, s.centre, axes, s.tmpl, Vec2::Zero());
  detail::setSimdEnabled(true);
  ASSERT_TRUE(simd.converged() && portable.converged());
  EXPECT_NEAR(simd.angleDeg, portable.angleDeg, 1e-3);
  EXPECT_NEAR((simd.offsetPx - portable.offsetPx).norm(), 0.0, 1e-3);
}

TEST(TemplateRotation, FlatOrEdgeTemplatesAreNotValid) {
  EXPECT_FALSE(prepareRotationTemplate(cv::Mat()).valid);
  EXPECT_FALSE(prepareRotationTemplate(cv::Mat(50, 50, CV_8UC1, cv::Scalar(90))).valid);
  EXPECT_FALSE(prepareRotationTemplate(cv::Mat(50, 50, CV_32FC1, cv::Scalar(0.5))).valid);
  EXPECT_FALSE(prepareRotationTemplate(cv::Mat(4, 4, CV_8UC1, cv::Scalar(90))).valid);
  // A straight vertical edge: nothing pins the shift along it.
  cv::Mat edge(50, 50, CV_8UC1, cv::Scalar(60));
  edge(cv::Rect(25, 0, 25, 50)).setTo(180);
  cv::GaussianBlur(edge, edge, cv::Size(0, 0), 1.5);
  EXPECT_FALSE(prepareRotationTemplate(edge).valid);
}

TEST(TemplateRotation, BadInputIsReportedNotACrash) {
  const TexturedView s = texturedView(41);
  const Eigen::Matrix2d axes = Eigen::Matrix2d::Identity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto status = [&](const cv::Mat& image, const Vec2& centre, const Vec2& start) {
    return refineMatchWithRotation(image, centre, axes, s.tmpl, start).status;
  };
  EXPECT_EQ(status(cv::Mat(), s.centre, Vec2::Zero()), RotationMatchStatus::kBadInput);
  cv::Mat wrongType;
  s.image.convertTo(wrongType, CV_32F);
  EXPECT_EQ(status(wrongType, s.centre, Vec2::Zero()), RotationMatchStatus::kBadInput);
  EXPECT_EQ(status(s.image, Vec2(nan, 10), Vec2::Zero()), RotationMatchStatus::kBadInput);
  EXPECT_EQ(status(s.image, s.centre, Vec2(nan, 0)), RotationMatchStatus::kBadInput);
  EXPECT_EQ(status(s.image, Vec2(5, 5), Vec2::Zero()), RotationMatchStatus::kOutsideImage);
  EXPECT_EQ(
      refineMatchWithRotation(s.image, s.centre, axes, RotationTemplate{}, Vec2::Zero()).status,
      RotationMatchStatus::kBadInput);
  // A flat image where the template should be: nothing to fit.
  cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(100));
  EXPECT_EQ(status(flat, s.centre, Vec2::Zero()), RotationMatchStatus::kNotConverged);
  RotationRefineOptions bad;
  bad.maxIterations = 0;
  EXPECT_FALSE(bad.check().empty());
  EXPECT_EQ(refineMatchWithRotation(s.image, s.centre, axes, s.tmpl, Vec2::Zero(), bad).status,
            RotationMatchStatus::kBadInput);
}

}  // namespace
}  // namespace vantage
