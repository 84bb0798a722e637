#include "core/vision/template_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "tests/core/test_random.h"

namespace vantage {
namespace {

const cv::Size kTemplateSize(50, 50);  // the paper's N = 50
const cv::Size kTargetSize(60, 56);    // search +-m = 5 px along u, +-n = 3 px along v

// Smoothed seeded noise of the given mean and standard deviation: a texture like rock or
// foliage at a distance. sigmaPx sets its correlation length.
cv::Mat texturedImage(cv::Size size, unsigned seed, double sigmaPx, double mean = 115.0,
                      double stddev = 25.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  cv::Mat1f f(size);
  for (float& v : f) v = noise(rng);
  cv::GaussianBlur(f, f, cv::Size(0, 0), sigmaPx);
  cv::Scalar m, s;
  cv::meanStdDev(f, m, s);
  cv::Mat out;
  f.convertTo(out, CV_8U, stddev / s[0], mean - stddev * m[0] / s[0]);
  return out;
}

cv::Mat uniformNoise(cv::Size size, unsigned seed) {
  cv::Mat out(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(out, cv::RNG::UNIFORM, 0, 256);
  return out;
}

// Image position of offset (du, dv) in the roll-removed frame around centre (eq. (1)).
Vec2 rollRemovedToImage(const Vec2& centre, double rollDeg, double du, double dv) {
  const double c = std::cos(degToRad(rollDeg)), s = std::sin(degToRad(rollDeg));
  return centre + Vec2(du * c - dv * s, du * s + dv * c);
}

Eigen::Matrix2d rollAxes(double rollDeg) {
  const double c = std::cos(degToRad(rollDeg)), s = std::sin(degToRad(rollDeg));
  Eigen::Matrix2d axes;
  axes << c, -s, s, c;
  return axes;
}

// Exact bilinear interpolation in double, per the header's sampling geometry: offset
// (du, dv) from the patch centre samples centre + axes (du, dv).
cv::Mat1d exactPatch(const cv::Mat& image, const Vec2& centre, const Eigen::Matrix2d& axes,
                     cv::Size size) {
  cv::Mat1d out(size);
  for (int j = 0; j < size.height; ++j) {
    for (int i = 0; i < size.width; ++i) {
      const Vec2 p = centre + axes * Vec2(i - 0.5 * (size.width - 1), j - 0.5 * (size.height - 1));
      const int x = std::min(static_cast<int>(std::floor(p.x())), image.cols - 2);
      const int y = std::min(static_cast<int>(std::floor(p.y())), image.rows - 2);
      const double fx = p.x() - x, fy = p.y() - y;
      auto at = [&](int yy, int xx) { return static_cast<double>(image.at<uint8_t>(yy, xx)); };
      out(j, i) = (1 - fy) * ((1 - fx) * at(y, x) + fx * at(y, x + 1)) +
                  fy * ((1 - fx) * at(y + 1, x) + fx * at(y + 1, x + 1));
    }
  }
  return out;
}

cv::Mat1d exactPatch(const cv::Mat& image, const Vec2& centre, double rollDeg, cv::Size size) {
  return exactPatch(image, centre, rollAxes(rollDeg), size);
}

// The same patch from cv::warpAffine (rotation about the centre, the inverse map given).
cv::Mat warpedPatch(const cv::Mat& image, const Vec2& centre, double rollDeg, cv::Size size) {
  const double c = std::cos(degToRad(rollDeg)), s = std::sin(degToRad(rollDeg));
  const double halfW = 0.5 * (size.width - 1), halfH = 0.5 * (size.height - 1);
  const cv::Matx23d patchToImage(c, -s, centre.x() - c * halfW + s * halfH,  //
                                 s, c, centre.y() - s * halfW - c * halfH);
  cv::Mat out;
  cv::warpAffine(image, out, patchToImage, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  return out;
}

double maxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat da, db;
  a.convertTo(da, CV_64F);
  b.convertTo(db, CV_64F);
  return cv::norm(da, db, cv::NORM_INF);
}

// Runs body with the AVX2 kernels (where the CPU has them) and with the portable ones.
void forEachKernel(const std::function<void()>& body) {
  for (bool simd : {true, false}) {
    SCOPED_TRACE(simd ? "simd" : "portable");
    detail::setSimdEnabled(simd);
    body();
  }
  detail::setSimdEnabled(true);
}

// The similarity surface from its definition, in double loops.
cv::Mat1d referenceSimilarity(const cv::Mat& target, const cv::Mat& tmpl, MatchScore score) {
  const int n = tmpl.rows * tmpl.cols;
  double tMean = 0;
  for (int y = 0; y < tmpl.rows; ++y)
    for (int x = 0; x < tmpl.cols; ++x) tMean += tmpl.at<uint8_t>(y, x);
  tMean /= n;
  double tVar = 0;  // sum (t - mean t)^2
  for (int y = 0; y < tmpl.rows; ++y)
    for (int x = 0; x < tmpl.cols; ++x) tVar += std::pow(tmpl.at<uint8_t>(y, x) - tMean, 2);
  cv::Mat1d out(target.rows - tmpl.rows + 1, target.cols - tmpl.cols + 1);
  for (int oy = 0; oy < out.rows; ++oy) {
    for (int ox = 0; ox < out.cols; ++ox) {
      double ssd = 0, iMean = 0;
      for (int y = 0; y < tmpl.rows; ++y) {
        for (int x = 0; x < tmpl.cols; ++x) {
          const double d = tmpl.at<uint8_t>(y, x) - target.at<uint8_t>(oy + y, ox + x);
          ssd += d * d;
          iMean += target.at<uint8_t>(oy + y, ox + x);
        }
      }
      iMean /= n;
      double cov = 0, iVar = 0;
      for (int y = 0; y < tmpl.rows; ++y) {
        for (int x = 0; x < tmpl.cols; ++x) {
          const double di = target.at<uint8_t>(oy + y, ox + x) - iMean;
          cov += (tmpl.at<uint8_t>(y, x) - tMean) * di;
          iVar += di * di;
        }
      }
      if (score == MatchScore::kSsd) {
        out(oy, ox) = tVar > 0 ? 1.0 - ssd / tVar : 0.0;
      } else {
        out(oy, ox) = tVar > 0 && iVar > 0 ? cov / std::sqrt(tVar * iVar) : 0.0;
      }
    }
  }
  return out;
}

MatchOptions optionsFor(MatchScore score) {
  MatchOptions o;
  o.score = score;
  return o;
}

const char* nameOf(MatchScore score) { return score == MatchScore::kSsd ? "SSD" : "ZNCC"; }

// --- sampleRotatedPatch ------------------------------------------------------------------

TEST(SampleRotatedPatch, RollZeroOnPixelCentresCopiesPixels) {
  const cv::Mat image = uniformNoise(cv::Size(200, 150), 1);
  forEachKernel([&] {
    cv::Mat out;
    // Even size: the centre index 24.5 sits at 100.5, so samples fall on columns 76 .. 125.
    ASSERT_TRUE(sampleRotatedPatch(image, Vec2(100.5, 80.5), 0.0, cv::Size(50, 50), out));
    EXPECT_EQ(maxAbsDiff(out, image(cv::Rect(76, 56, 50, 50))), 0.0);
    // Odd size: the centre index 30 sits on pixel (70, 40).
    ASSERT_TRUE(sampleRotatedPatch(image, Vec2(70, 40), 0.0, cv::Size(61, 57), out));
    EXPECT_EQ(maxAbsDiff(out, image(cv::Rect(40, 12, 61, 57))), 0.0);
  });
}

TEST(SampleRotatedPatch, RollTurnsThePatchAxesAsDocumented) {
  const cv::Mat image = uniformNoise(cv::Size(200, 150), 2);
  forEachKernel([&] {
    cv::Mat out;
    // Roll 90: u runs along (0, 1) (down the image), v along (-1, 0).
    ASSERT_TRUE(sampleRotatedPatch(image, Vec2(100, 70), 90.0, cv::Size(41, 31), out));
    for (int j = 0; j < out.rows; ++j) {
      for (int i = 0; i < out.cols; ++i) {
        const int du = i - 20, dv = j - 15;
        ASSERT_EQ(out.at<uint8_t>(j, i), image.at<uint8_t>(70 + du, 100 - dv)) << i << "," << j;
      }
    }
    // Roll 180 mirrors both axes.
    ASSERT_TRUE(sampleRotatedPatch(image, Vec2(100, 70), 180.0, cv::Size(41, 31), out));
    cv::Mat flipped;
    cv::flip(image(cv::Rect(80, 55, 41, 31)), flipped, -1);
    EXPECT_EQ(maxAbsDiff(out, flipped), 0.0);
  });
}

TEST(SampleRotatedPatch, MatchesWarpAffineAndExactBilinear) {
  // OpenCV quantises positions to 1/32 px, Vantage to 1/256 px: on a texture whose gradients
  // stay below about 20 grey levels per px both are within a grey level of each other. The
  // exact reference takes a rougher one.
  const cv::Mat smooth = texturedImage(cv::Size(320, 240), 3, 3.0, 120.0, 30.0);
  const cv::Mat rough = texturedImage(cv::Size(320, 240), 3, 1.0, 120.0, 40.0);
  test::Random random(4);
  forEachKernel([&] {
    for (double roll : {-30.0, -7.3, 0.0, 7.3, 30.0, 135.0, -100.0}) {
      for (int k = 0; k < 5; ++k) {
        const Vec2 centre(random.uniform(80, 240), random.uniform(80, 160));
        SCOPED_TRACE("roll " + std::to_string(roll) + " centre " + std::to_string(centre.x()) +
                     ", " + std::to_string(centre.y()));
        for (cv::Size size : {kTargetSize, kTemplateSize, cv::Size(13, 7)}) {
          cv::Mat out;
          ASSERT_TRUE(sampleRotatedPatch(smooth, centre, roll, size, out));
          ASSERT_EQ(out.size(), size);
          ASSERT_EQ(out.type(), CV_8UC1);
          EXPECT_LE(maxAbsDiff(out, warpedPatch(smooth, centre, roll, size)), 1.0);
          ASSERT_TRUE(sampleRotatedPatch(rough, centre, roll, size, out));
          const cv::Mat1d exact = exactPatch(rough, centre, roll, size);
          // Rounding to integers (0.5) and positions to 1/256 px (gradients here reach about
          // 100 grey levels per px: 0.2).
          EXPECT_LE(maxAbsDiff(out, exact), 0.75);
          cv::Mat1d diff;
          cv::absdiff(cv::Mat1d(out), exact, diff);
          EXPECT_LT(cv::mean(diff)[0], 0.32);  // rounding alone: 0.25
        }
      }
    }
  });
}

TEST(SampleAffinePatch, GeneralAxesMatchExactBilinear) {
  const cv::Mat image = texturedImage(cv::Size(320, 240), 12, 1.0, 120.0, 40.0);
  Eigen::Matrix2d axes;
  axes << 1.3, 0.2, -0.1, 0.8;  // scaled, sheared, and turned
  forEachKernel([&] {
    cv::Mat out;
    ASSERT_TRUE(sampleAffinePatch(image, Vec2(160.3, 120.8), axes, kTargetSize, out));
    EXPECT_LE(maxAbsDiff(out, exactPatch(image, Vec2(160.3, 120.8), axes, kTargetSize)), 0.75);
    // A rotation is sampleRotatedPatch, exactly.
    cv::Mat rotated;
    ASSERT_TRUE(sampleAffinePatch(image, Vec2(150.6, 110.1), rollAxes(-23.0), kTargetSize, out));
    ASSERT_TRUE(sampleRotatedPatch(image, Vec2(150.6, 110.1), -23.0, kTargetSize, rotated));
    EXPECT_EQ(maxAbsDiff(out, rotated), 0.0);
    // Twice the scale needs twice the room.
    EXPECT_TRUE(
        sampleAffinePatch(image, Vec2(40, 60), Eigen::Matrix2d::Identity(), kTemplateSize, out));
    EXPECT_FALSE(sampleAffinePatch(image, Vec2(40, 60), 2.0 * Eigen::Matrix2d::Identity(),
                                   kTemplateSize, out));
  });
}

TEST(SampleRotatedPatch, SimdAndPortableAgreeExactly) {
  const cv::Mat image = uniformNoise(cv::Size(160, 120), 5);
  test::Random random(6);
  for (int k = 0; k < 50; ++k) {
    const Vec2 centre(random.uniform(45, 115), random.uniform(45, 75));
    const double roll = random.uniform(-180, 180);
    const cv::Size size(static_cast<int>(random.uniform(1, 60)),
                        static_cast<int>(random.uniform(1, 60)));
    cv::Mat simd, portable;
    detail::setSimdEnabled(true);
    const bool okSimd = sampleRotatedPatch(image, centre, roll, size, simd);
    detail::setSimdEnabled(false);
    const bool okPortable = sampleRotatedPatch(image, centre, roll, size, portable);
    detail::setSimdEnabled(true);
    ASSERT_EQ(okSimd, okPortable);
    if (okSimd) {
      EXPECT_EQ(maxAbsDiff(simd, portable), 0.0) << k;
    }
  }
}

TEST(SampleRotatedPatch, RefusesSamplesOutsideTheImage) {
  const cv::Mat image = uniformNoise(cv::Size(100, 80), 7);
  forEachKernel([&] {
    cv::Mat out;
    // The pixel centres' extent [0, 99] x [0, 79] is inside, even exactly on its edge.
    EXPECT_TRUE(sampleRotatedPatch(image, Vec2(24.5, 24.5), 0.0, kTemplateSize, out));
    EXPECT_EQ(maxAbsDiff(out, image(cv::Rect(0, 0, 50, 50))), 0.0);
    EXPECT_TRUE(sampleRotatedPatch(image, Vec2(99 - 24.5, 79 - 24.5), 0.0, kTemplateSize, out));
    EXPECT_EQ(maxAbsDiff(out, image(cv::Rect(50, 30, 50, 50))), 0.0);
    EXPECT_FALSE(sampleRotatedPatch(image, Vec2(24.49, 40), 0.0, kTemplateSize, out));
    EXPECT_FALSE(sampleRotatedPatch(image, Vec2(75.01, 40), 0.0, kTemplateSize, out));
    EXPECT_FALSE(sampleRotatedPatch(image, Vec2(50, 24.4), 0.0, kTemplateSize, out));
    EXPECT_FALSE(sampleRotatedPatch(image, Vec2(50, 55), 0.0, kTemplateSize, out));
    // Rolled, the corners reach further: at 45 deg a 50 x 50 patch needs +-34.65 px.
    EXPECT_TRUE(sampleRotatedPatch(image, Vec2(50, 30), 0.0, kTemplateSize, out));
    EXPECT_FALSE(sampleRotatedPatch(image, Vec2(50, 30), 45.0, kTemplateSize, out));
    EXPECT_TRUE(sampleRotatedPatch(image, Vec2(50, 30), 45.0, cv::Size(40, 40), out));
    EXPECT_FALSE(sampleRotatedPatch(image, Vec2(NAN, 40), 0.0, kTemplateSize, out));
    EXPECT_FALSE(sampleRotatedPatch(image, Vec2(50, 40), NAN, kTemplateSize, out));
    EXPECT_FALSE(sampleRotatedPatch(image, Vec2(500, 40), 0.0, cv::Size(3, 3), out));
  });
}

TEST(SampleRotatedPatch, SamplesOnTheLastRowAndColumnAreExact) {
  // Rolled patches touching the far edges take the clamped path; a view into a larger image
  // (a step wider than its columns) checks the addressing.
  const cv::Mat big = texturedImage(cv::Size(140, 110), 8, 1.0, 120.0, 40.0);
  const cv::Mat image = big(cv::Rect(10, 12, 100, 80));
  const double halfDiag = 24.5 * std::sqrt(2.0) + 1e-9;  // margin for the corners' rounding
  forEachKernel([&] {
    for (const Vec2& centre : {Vec2(99 - halfDiag, 79 - halfDiag), Vec2(halfDiag, halfDiag),
                               Vec2(99 - halfDiag, halfDiag)}) {
      cv::Mat out;
      ASSERT_TRUE(sampleRotatedPatch(image, centre, 45.0, kTemplateSize, out));
      EXPECT_LE(maxAbsDiff(out, exactPatch(image, centre, 45.0, kTemplateSize)), 1.0);
    }
    cv::Mat fromView, fromWhole;
    ASSERT_TRUE(sampleRotatedPatch(image, Vec2(50.3, 40.8), 17.0, kTemplateSize, fromView));
    ASSERT_TRUE(sampleRotatedPatch(big, Vec2(60.3, 52.8), 17.0, kTemplateSize, fromWhole));
    EXPECT_EQ(maxAbsDiff(fromView, fromWhole), 0.0);
  });
}

// --- matchTemplate -----------------------------------------------------------------------

// A landmark at a sub-pixel position; the template is cut there with the roll, the target
// around a prediction that misses it by (du, dv) in the roll-removed frame.
struct Scene {
  cv::Mat tmpl, target;
  Vec2 trueOffset;
};

Scene makeScene(const cv::Mat& image, const cv::Mat& targetImage, const Vec2& landmark, double roll,
                const Vec2& offset, cv::Size targetSize = kTargetSize) {
  Scene s;
  s.trueOffset = offset;
  const bool okTemplate = sampleRotatedPatch(image, landmark, roll, kTemplateSize, s.tmpl);
  const Vec2 predicted = rollRemovedToImage(landmark, roll, -offset.x(), -offset.y());
  const bool okTarget = sampleRotatedPatch(targetImage, predicted, roll, targetSize, s.target);
  EXPECT_TRUE(okTemplate && okTarget);
  return s;
}

TEST(MatchTemplate, RecoversKnownOffsetsAtEveryRoll) {
  const cv::Mat image = texturedImage(cv::Size(640, 480), 10, 2.0);
  const std::vector<Vec2> offsets = {{2.3, -1.4},  {-3.7, 0.6},  {0.45, 2.2},
                                     {-0.2, -0.3}, {4.4, -2.45}, {0.0, 0.0}};
  test::Random random(11);
  forEachKernel([&] {
    for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
      for (double roll : {-30.0, 0.0, 30.0}) {
        for (const Vec2& offset : offsets) {
          // v drawn first, the order gcc evaluates the two arguments in (compilers differ):
          // with clang's order one scene's similarity for the {4.4, -2.45} case peaked at
          // -3 px, on the window's border.
          const double v = random.uniform(100, 380);
          const Vec2 landmark(random.uniform(100, 540), v);
          SCOPED_TRACE(std::string(nameOf(score)) + " roll " + std::to_string(roll) + " offset " +
                       std::to_string(offset.x()) + ", " + std::to_string(offset.y()));
          const Scene s = makeScene(image, image, landmark, roll, offset);
          const MatchResult r = matchTemplate(s.target, s.tmpl, optionsFor(score));
          EXPECT_TRUE(r.reliable);
          EXPECT_FALSE(r.onBorder);
          EXPECT_GT(r.similarity, 0.9);
          // The 3x3 it excludes is narrow for a smooth texture: ZNCC is still about 0.8 two
          // pixels from the peak.
          EXPECT_GT(r.distinctiveness, 0.05);
          EXPECT_LE(std::abs(r.offsetPx.x() - offset.x()), 0.1);
          EXPECT_LE(std::abs(r.offsetPx.y() - offset.y()), 0.1);
        }
      }
    }
  });
}

TEST(MatchTemplate, SimilarityMapEqualsTheDefinition) {
  // Unsmoothed full-range noise (products up to 255^2) and sizes that are not multiples of
  // the SIMD width, including the paper's.
  struct Case {
    cv::Size tmpl, target;
  };
  const std::vector<Case> cases = {{kTemplateSize, kTargetSize},
                                   {cv::Size(37, 23), cv::Size(52, 40)},
                                   {cv::Size(16, 16), cv::Size(16, 20)},
                                   {cv::Size(5, 9), cv::Size(30, 12)},
                                   {cv::Size(70, 64), cv::Size(71, 80)}};
  unsigned seed = 20;
  forEachKernel([&] {
    for (const Case& c : cases) {
      const cv::Mat target = uniformNoise(c.target, seed++);
      cv::Mat tmpl = uniformNoise(c.tmpl, seed++);
      // Half of it a noisy copy of a window, so the surface has a real peak.
      cv::addWeighted(tmpl, 0.5, target(cv::Rect(cv::Point(c.target - c.tmpl) / 2, c.tmpl)), 0.5,
                      0.0, tmpl);
      for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
        SCOPED_TRACE(std::string(nameOf(score)) + " " + std::to_string(c.tmpl.width) + "x" +
                     std::to_string(c.tmpl.height));
        const cv::Mat map = matchSimilarityMap(target, tmpl, score);
        const cv::Mat1d reference = referenceSimilarity(target, tmpl, score);
        ASSERT_EQ(map.size(), reference.size());
        ASSERT_EQ(map.type(), CV_64FC1);
        EXPECT_LE(cv::norm(map, reference, cv::NORM_INF), 1e-9);
        // matchTemplate's integer peak is the map's maximum.
        const MatchResult r = matchTemplate(target, tmpl, optionsFor(score));
        double best = 0;
        cv::Point at;
        cv::minMaxLoc(reference, nullptr, &best, nullptr, &at);
        EXPECT_NEAR(r.similarity, best, 1e-9);
        EXPECT_LE(std::abs(r.offsetPx.x() - (at.x - 0.5 * (reference.cols - 1))), 0.5);
        EXPECT_LE(std::abs(r.offsetPx.y() - (at.y - 0.5 * (reference.rows - 1))), 0.5);
      }
    }
  });
}

TEST(MatchTemplate, WorksOnViewsAndOddSizeDifferences) {
  const cv::Mat image = texturedImage(cv::Size(300, 300), 35, 2.0);
  // A 61 x 57 target: 12 x 8 placements, whose centre lies between two of them.
  const Scene s =
      makeScene(image, image, Vec2(150.3, 140.8), 9.0, Vec2(1.3, -0.8), cv::Size(61, 57));
  // The same pixels as views into larger images (rows further apart than their width).
  cv::Mat bigTarget(100, 100, CV_8UC1, cv::Scalar(0)), bigTemplate(80, 90, CV_8UC1);
  s.target.copyTo(bigTarget(cv::Rect(7, 9, 61, 57)));
  s.tmpl.copyTo(bigTemplate(cv::Rect(13, 4, 50, 50)));
  const cv::Mat targetView = bigTarget(cv::Rect(7, 9, 61, 57));
  const cv::Mat templateView = bigTemplate(cv::Rect(13, 4, 50, 50));
  forEachKernel([&] {
    for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
      SCOPED_TRACE(nameOf(score));
      const MatchResult r = matchTemplate(s.target, s.tmpl, optionsFor(score));
      EXPECT_TRUE(r.reliable);
      EXPECT_LE((r.offsetPx - s.trueOffset).cwiseAbs().maxCoeff(), 0.1);
      const MatchResult v = matchTemplate(targetView, templateView, optionsFor(score));
      EXPECT_EQ(v.offsetPx, r.offsetPx);
      EXPECT_EQ(v.similarity, r.similarity);
    }
  });
}

TEST(MatchTemplate, SsdAgreesWithOpenCv) {
  const cv::Mat target = uniformNoise(kTargetSize, 30);
  const cv::Mat tmpl = uniformNoise(kTemplateSize, 31);
  cv::Mat ssd;
  cv::matchTemplate(target, tmpl, ssd, cv::TM_SQDIFF);
  cv::Scalar mean, stddev;
  cv::meanStdDev(tmpl, mean, stddev);
  const double tVar = stddev[0] * stddev[0] * tmpl.total();
  cv::Mat1d expected;
  ssd.convertTo(expected, CV_64F, -1.0 / tVar, 1.0);
  // OpenCV's float result is not exact: relative 1e-5 of SSDs around 5e7.
  EXPECT_LE(cv::norm(matchSimilarityMap(target, tmpl, MatchScore::kSsd), expected, cv::NORM_INF),
            1e-4);
}

TEST(MatchTemplate, FlatPatchesAreNotDetections) {
  const cv::Mat image = texturedImage(cv::Size(200, 200), 40, 2.0);
  const Scene s = makeScene(image, image, Vec2(100.3, 99.6), 12.0, Vec2(1.2, -0.7));
  const cv::Mat flatTarget(kTargetSize, CV_8UC1, cv::Scalar(115));
  const cv::Mat flatTemplate(kTemplateSize, CV_8UC1, cv::Scalar(115));
  forEachKernel([&] {
    for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
      SCOPED_TRACE(nameOf(score));
      // A flat target: SSD similarity at most 0 (reached at the template's mean), ZNCC
      // undefined and reported as 0.
      MatchResult r = matchTemplate(flatTarget, s.tmpl, optionsFor(score));
      EXPECT_LE(r.similarity, 0.01);
      EXPECT_FALSE(r.reliable);
      // A flat template matches nothing.
      r = matchTemplate(s.target, flatTemplate, optionsFor(score));
      EXPECT_EQ(r.similarity, 0.0);
      EXPECT_FALSE(r.reliable);
    }
  });
}

TEST(MatchTemplate, ZnccIgnoresBrightnessAndSsdDoesNot) {
  const cv::Mat image = texturedImage(cv::Size(300, 300), 50, 2.0, 115.0, 20.0);
  struct Change {
    double gain, bias;
  };
  forEachKernel([&] {
    for (const Change& change : {Change{1.4, 10.0}, Change{0.6, 20.0}, Change{1.0, 30.0}}) {
      SCOPED_TRACE("gain " + std::to_string(change.gain) + " bias " + std::to_string(change.bias));
      cv::Mat relit;
      image.convertTo(relit, CV_8U, change.gain, change.bias);
      const Scene s = makeScene(image, relit, Vec2(150.4, 149.7), -8.0, Vec2(-2.6, 1.3));
      const MatchResult zncc = matchTemplate(s.target, s.tmpl, optionsFor(MatchScore::kZncc));
      EXPECT_TRUE(zncc.reliable);
      EXPECT_GT(zncc.similarity, 0.95);
      EXPECT_LE((zncc.offsetPx - s.trueOffset).cwiseAbs().maxCoeff(), 0.1);
      const MatchResult ssd = matchTemplate(s.target, s.tmpl, optionsFor(MatchScore::kSsd));
      EXPECT_LT(ssd.similarity, 0.6);
      EXPECT_FALSE(ssd.reliable);
    }
  });
}

TEST(MatchTemplate, PeakOnTheBorderIsFlagged) {
  const cv::Mat image = texturedImage(cv::Size(300, 300), 60, 2.0);
  forEachKernel([&] {
    for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
      SCOPED_TRACE(nameOf(score));
      // Beyond the +-5 px window along u: the best it can do is its edge, with no fit there.
      Scene s = makeScene(image, image, Vec2(150.2, 150.9), 5.0, Vec2(6.5, 0.8));
      MatchResult r = matchTemplate(s.target, s.tmpl, optionsFor(score));
      EXPECT_TRUE(r.onBorder);
      EXPECT_FALSE(r.reliable);
      EXPECT_EQ(r.offsetPx.x(), 5.0);
      EXPECT_NEAR(r.offsetPx.y(), 0.8, 0.5);
      // Beyond the +-3 px along v.
      s = makeScene(image, image, Vec2(150.2, 150.9), 5.0, Vec2(-1.0, -4.2));
      r = matchTemplate(s.target, s.tmpl, optionsFor(score));
      EXPECT_TRUE(r.onBorder);
      EXPECT_FALSE(r.reliable);
      EXPECT_EQ(r.offsetPx.y(), -3.0);
      // Exactly on the edge is still on the border.
      s = makeScene(image, image, Vec2(150.2, 150.9), 5.0, Vec2(-5.0, 0.0));
      r = matchTemplate(s.target, s.tmpl, optionsFor(score));
      EXPECT_TRUE(r.onBorder);
      EXPECT_FALSE(r.reliable);
      EXPECT_GT(r.similarity, 0.9);
    }
  });
}

// --- matchTemplateWide -------------------------------------------------------------------

TEST(MatchTemplateWide, RecoversA40PxOffset) {
  const cv::Mat image = texturedImage(cv::Size(640, 480), 70, 2.0);
  const cv::Size wide(150, 150);  // +-50 px
  forEachKernel([&] {
    for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
      for (const Vec2& offset : {Vec2(40.3, -25.6), Vec2(-38.8, 41.2), Vec2(-12.4, -40.0)}) {
        SCOPED_TRACE(std::string(nameOf(score)) + " offset " + std::to_string(offset.x()) + ", " +
                     std::to_string(offset.y()));
        const Scene s = makeScene(image, image, Vec2(320.6, 240.2), 12.0, offset, wide);
        const MatchResult r = matchTemplateWide(s.target, s.tmpl, optionsFor(score));
        EXPECT_TRUE(r.reliable);
        EXPECT_GT(r.similarity, 0.9);
        EXPECT_GT(r.distinctiveness, 0.2);
        EXPECT_LE((r.offsetPx - offset).cwiseAbs().maxCoeff(), 0.1);
        // Coarse to fine finds what the exhaustive search finds.
        const MatchResult full = matchTemplate(s.target, s.tmpl, optionsFor(score));
        EXPECT_LE((r.offsetPx - full.offsetPx).norm(), 1e-12);
        EXPECT_NEAR(r.similarity, full.similarity, 1e-12);
      }
    }
  });
}

TEST(MatchTemplateWide, SmallWindowIsAPlainSearchAndTheBorderIsTheWholeWindow) {
  const cv::Mat image = texturedImage(cv::Size(300, 300), 71, 2.0);
  const Scene s = makeScene(image, image, Vec2(150.5, 150.5), 0.0, Vec2(2.2, -1.1));
  const MatchResult narrow = matchTemplate(s.target, s.tmpl, MatchOptions());
  const MatchResult wide = matchTemplateWide(s.target, s.tmpl, MatchOptions());
  EXPECT_EQ(narrow.offsetPx, wide.offsetPx);
  EXPECT_EQ(narrow.distinctiveness, wide.distinctiveness);
  // Beyond a 150 x 150 window: on its border.
  const Scene far =
      makeScene(image, image, Vec2(150.5, 150.5), 0.0, Vec2(57.0, 10.0), cv::Size(150, 150));
  const MatchResult r = matchTemplateWide(far.target, far.tmpl, MatchOptions());
  EXPECT_TRUE(r.onBorder);
  EXPECT_FALSE(r.reliable);
}

// --- assessTemplate ----------------------------------------------------------------------

TEST(AssessTemplate, TextureIsTheMeanSquaredGradient) {
  // A ramp of 3 grey levels per px along u and 2 along v: 3^2 + 2^2 everywhere.
  cv::Mat ramp(kTemplateSize, CV_8UC1);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x)
      ramp.at<uint8_t>(y, x) = static_cast<uint8_t>(3 * x + 2 * y);
  const TemplateQuality q = assessTemplate(ramp, uniformNoise(kTargetSize, 80), MatchScore::kSsd);
  EXPECT_DOUBLE_EQ(q.texture, 13.0);
  EXPECT_TRUE(q.weakTexture);
}

TEST(AssessTemplate, FlatTemplateIsWeak) {
  const cv::Mat flat(kTemplateSize, CV_8UC1, cv::Scalar(90));
  const cv::Mat target(kTargetSize, CV_8UC1, cv::Scalar(90));
  for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
    const TemplateQuality q = assessTemplate(flat, target, score);
    EXPECT_EQ(q.texture, 0.0);
    EXPECT_TRUE(q.weakTexture);
    EXPECT_EQ(q.uniqueness, 0.0);
    EXPECT_TRUE(q.weakUniqueness);
  }
}

TEST(AssessTemplate, StripesRepeatingInsideTheWindowAreNotUnique) {
  // Vertical stripes of period 4 px (inside the +-5 px search): strong texture, but a copy
  // 4 px away. Also a slanted pattern of period 5 along v against a wider selector window.
  cv::Mat stripes(300, 300, CV_8UC1), slanted(300, 300, CV_8UC1);
  for (int y = 0; y < 300; ++y) {
    for (int x = 0; x < 300; ++x) {
      stripes.at<uint8_t>(y, x) =
          cv::saturate_cast<uint8_t>(120 + 60 * std::sin(2 * kPi * x / 4.0));
      slanted.at<uint8_t>(y, x) =
          cv::saturate_cast<uint8_t>(120 + 60 * std::cos(2 * kPi * (y + 0.3 * x) / 5.0));
    }
  }
  const Vec2 centre(150, 150);
  for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
    SCOPED_TRACE(nameOf(score));
    cv::Mat tmpl, target;
    ASSERT_TRUE(sampleRotatedPatch(stripes, centre, 0.0, kTemplateSize, tmpl));
    ASSERT_TRUE(sampleRotatedPatch(stripes, centre, 0.0, kTargetSize, target));
    TemplateQuality q = assessTemplate(tmpl, target, score);
    EXPECT_FALSE(q.weakTexture);
    EXPECT_LT(q.uniqueness, 0.05);
    EXPECT_TRUE(q.weakUniqueness);
    ASSERT_TRUE(sampleRotatedPatch(slanted, centre, 0.0, kTemplateSize, tmpl));
    ASSERT_TRUE(sampleRotatedPatch(slanted, centre, 0.0, cv::Size(90, 90), target));
    q = assessTemplate(tmpl, target, score);
    EXPECT_FALSE(q.weakTexture);
    EXPECT_LT(q.uniqueness, 0.1);
    EXPECT_TRUE(q.weakUniqueness);
  }
}

TEST(AssessTemplate, RandomTextureIsUnique) {
  const cv::Mat image = texturedImage(cv::Size(300, 300), 90, 1.0);
  test::Random random(91);
  forEachKernel([&] {
    for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
      for (int k = 0; k < 5; ++k) {
        SCOPED_TRACE(nameOf(score));
        const Vec2 centre(random.uniform(80, 220), random.uniform(80, 220));
        const double roll = random.uniform(-30, 30);
        cv::Mat tmpl, target, wide;
        ASSERT_TRUE(sampleRotatedPatch(image, centre, roll, kTemplateSize, tmpl));
        ASSERT_TRUE(sampleRotatedPatch(image, centre, roll, kTargetSize, target));
        ASSERT_TRUE(sampleRotatedPatch(image, centre, roll, cv::Size(120, 120), wide));
        for (const cv::Mat* t : {&target, &wide}) {
          const TemplateQuality q = assessTemplate(tmpl, *t, score);
          EXPECT_GT(q.texture, 100.0);
          EXPECT_FALSE(q.weakTexture);
          // Just outside the main lobe rho is about 0.5: ZNCC uniqueness tops out near 0.5,
          // SSD's (2 rho - 1) near 1.
          EXPECT_GT(q.uniqueness, score == MatchScore::kSsd ? 0.8 : 0.4);
          EXPECT_FALSE(q.weakUniqueness);
        }
      }
    }
  });
}

TEST(AssessTemplate, BlurWidensTheMainLobeWithoutCostingUniqueness) {
  // The same kind of texture seen 4x magnified (a landmark rendered from a coarse panorama):
  // the similarity stays high for several pixels around the peak, which is not a competitor.
  const cv::Mat image = texturedImage(cv::Size(300, 300), 92, 4.0);
  for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
    SCOPED_TRACE(nameOf(score));
    cv::Mat tmpl, target;
    ASSERT_TRUE(sampleRotatedPatch(image, Vec2(150.2, 149.6), 3.0, kTemplateSize, tmpl));
    ASSERT_TRUE(sampleRotatedPatch(image, Vec2(150.2, 149.6), 3.0, cv::Size(90, 90), target));
    const cv::Mat map = matchSimilarityMap(target, tmpl, score);
    EXPECT_GT(map.at<double>(20, 22), score == MatchScore::kSsd ? 0.4 : 0.7);  // 2 px away
    const TemplateQuality q = assessTemplate(tmpl, target, score);
    EXPECT_FALSE(q.weakUniqueness) << q.uniqueness;
  }
}

TEST(AssessTemplate, AnEdgeAlongUCannotBeLocatedAlongIt) {
  // A horizontal edge (the skyline case): sliding the template along u keeps the match, so
  // it says nothing about azimuth however strong its texture.
  cv::Mat edge(200, 200, CV_8UC1);
  for (int y = 0; y < edge.rows; ++y) {
    edge.row(y).setTo(cv::saturate_cast<uint8_t>(60 + 120 / (1 + std::exp(-(y - 100.0) / 2.0))));
  }
  for (MatchScore score : {MatchScore::kSsd, MatchScore::kZncc}) {
    SCOPED_TRACE(nameOf(score));
    cv::Mat tmpl, target;
    ASSERT_TRUE(sampleRotatedPatch(edge, Vec2(100, 100), 0.0, kTemplateSize, tmpl));
    ASSERT_TRUE(sampleRotatedPatch(edge, Vec2(100, 100), 0.0, kTargetSize, target));
    const TemplateQuality q = assessTemplate(tmpl, target, score);
    EXPECT_FALSE(q.weakTexture);
    EXPECT_EQ(q.uniqueness, 0.0);
    EXPECT_TRUE(q.weakUniqueness);
  }
}

}  // namespace
}  // namespace vantage
