// The snap of a traced segment to the edge under it, on a camera frame synthesised with a
// known straight building edge and on a panorama: the fitted great circle is the edge's to a
// stated fraction of a pixel, vertices move onto it, and a segment with no edge or out of
// view says so instead of fitting something.
#include "core/vision/great_circle_edge.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/sensor/panorama.h"

namespace vantage {
namespace {

// A dark facade (grey 60) on a bright sky (210), 200 m ahead of the camera frame C0 of
// orientation R0: x in [-40, 30] m, y in [-20, 45] m, z = -200 m (camera frame axes).
struct Facade {
  Mat3 R0 = fromEuler(0.0, 0.0, 0.0);
  double x0 = -40, x1 = 30, y0 = -20, y1 = 45, z = -200;
  // Corners in W: bottom-left, top-left, top-right, bottom-right.
  Vec3 cornerW(int i) const {
    const double xs[4] = {x0, x0, x1, x1}, ys[4] = {y0, y1, y1, y0};
    return R0.transpose() * Vec3(xs[i], ys[i], z);
  }
  bool dark(const Vec3& dW) const {
    const Vec3 d = R0 * dW;
    if (d.z() >= -1e-9) return false;
    const Vec3 p = d * (z / d.z());
    return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1;
  }
};

// The camera's view at R_VW, 4 x 4 samples a pixel: each edge at its exact place.
cv::Mat facadeView(const Facade& f, const PinholeCamera& camera, const Mat3& R_VW) {
  cv::Mat img(camera.height(), camera.width(), CV_8UC1);
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      int dark = 0;
      for (int k = 0; k < 16; ++k) {
        const Vec2 px(u - 0.375 + 0.25 * (k % 4), v - 0.375 + 0.25 * (k / 4));
        dark += f.dark(R_VW.transpose() * camera.backProject(px));
      }
      img.at<uint8_t>(v, u) = static_cast<uint8_t>(210 - 150 * dark / 16);
    }
  }
  return img;
}

// The farthest, in pixels of the sampler, that points of the true edge from a to b lie off
// the fitted circle.
double worstOffPx(const GreatCircleFit& fit, const Vec3& a, const Vec3& b, double radPerPx) {
  double worst = 0;
  for (int i = 0; i <= 20; ++i) {
    const Vec3 p = (a + (b - a) * (i / 20.0)).normalized();
    worst = std::max(worst, std::abs(std::asin(fit.normal.dot(p))) / radPerPx);
  }
  return worst;
}

TEST(GreatCircleEdge, SnapsSegmentsClickedOffTheEdgesOfACameraFrame) {
  const PinholeCamera camera(CameraIntrinsics::paperCamera());
  Facade f;
  f.R0 = fromEuler(0.0, 0.0, 30.0);
  // A view pitched up and rolled, so that no edge runs along the pixel grid.
  const Mat3 R_VW = fromEuler(6.0, 8.0, 27.0);
  const CameraFrameSampler sampler(facadeView(f, camera, R_VW), camera.intrinsics(), R_VW);
  EXPECT_NEAR(sampler.radPerPx(), 1.0 / camera.intrinsics().fx, 1e-15);

  // Clicked by eye: each corner up to 2 px off, the bottom ends 20 px above the bottom.
  auto clicked = [&](int i, const Vec2& offPx) {
    const Vec2 px = camera.project(R_VW * f.cornerW(i)).pixel + offPx;
    return Vec3((R_VW.transpose() * camera.backProject(px)).normalized());
  };
  const std::vector<Vec3> d = {clicked(0, {1.6, -20.0}), clicked(1, {-1.5, 2.0}),
                               clicked(2, {2.0, -1.2}), clicked(3, {-1.8, -20.0})};
  std::vector<GreatCircleFit> fits;
  for (size_t i = 0; i + 1 < d.size(); ++i) {
    fits.push_back(fitGreatCircleEdge(sampler, d[i], d[i + 1]));
    const GreatCircleFit& fit = fits.back();
    ASSERT_TRUE(fit.ok) << i << ": " << fit.why;
    EXPECT_EQ(fit.why, "");
    EXPECT_GT(fit.inliers, fit.tried * 3 / 4) << i;
    EXPECT_LT(fit.rmsPx, 0.1) << i;
    const int a = static_cast<int>(i), b = a + 1;
    const double off =
        worstOffPx(fit, f.cornerW(a).normalized(), f.cornerW(b).normalized(), sampler.radPerPx());
    EXPECT_LT(off, 0.1) << "segment " << i << " lies " << off << " px off its edge";
    std::printf("camera frame, segment %zu: %d/%d edge points, rms %.3f px, edge off %.3f px\n", i,
                fit.inliers, fit.tried, fit.rmsPx, off);
  }
  const std::vector<Vec3> s = snapPolyline(d, fits);
  ASSERT_EQ(s.size(), 4u);
  for (int i : {1, 2}) {  // the top corners: where the fitted edges meet
    const Vec2 got = camera.project(R_VW * s[static_cast<size_t>(i)]).pixel;
    const Vec2 truth = camera.project(R_VW * f.cornerW(i)).pixel;
    EXPECT_LT((got - truth).norm(), 0.15) << "corner " << i;
    std::printf("camera frame, corner %d snapped %.3f px from the truth (clicked 2.5 px off)\n", i,
                (got - truth).norm());
  }
  for (int i : {0, 3}) {  // the bottom ends: on their vertical edge, still 20 px up
    const GreatCircleFit& edge = fits[i == 0 ? 0 : 2];
    EXPECT_LT(std::abs(edge.normal.dot(s[static_cast<size_t>(i)])), 1e-12);
    const Vec2 got = camera.project(R_VW * s[static_cast<size_t>(i)]).pixel;
    const Vec2 truth = camera.project(R_VW * f.cornerW(i)).pixel;
    EXPECT_NEAR((got - truth).norm(), 20.0, 2.5) << i;
  }
}

TEST(GreatCircleEdge, SaysWhyASegmentIsNotFitted) {
  const PinholeCamera camera(CameraIntrinsics::paperCamera());
  const Facade f;
  const Mat3 R_VW = Mat3::Identity();
  const CameraFrameSampler sampler(facadeView(f, camera, R_VW), camera.intrinsics(), R_VW);
  auto at = [&](double u, double v) { return Vec3(camera.backProject(Vec2(u, v))); };
  // On the sky, 30 px above the facade's top: no edge within the search.
  const double topV = camera.project(f.cornerW(1)).pixel.y();
  GreatCircleFit fit = fitGreatCircleEdge(sampler, at(100, topV - 30), at(500, topV - 30));
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.why.find("no edge under it"), std::string::npos) << fit.why;
  EXPECT_GT(fit.tried, 100);
  // Behind the camera.
  fit = fitGreatCircleEdge(sampler, Vec3(0, 0, 1), Vec3(0.2, 0, 1).normalized());
  EXPECT_FALSE(fit.ok);
  EXPECT_EQ(fit.why, "not in view");
  EXPECT_EQ(fit.tried, 0);
  // Its two ends one direction.
  fit = fitGreatCircleEdge(sampler, at(10, 10), at(10, 10));
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.why.find("one direction"), std::string::npos);
  // Half out of the image: fitted on the part in it.
  const Vec2 tl = camera.project(f.cornerW(1)).pixel;
  fit = fitGreatCircleEdge(sampler, at(tl.x(), tl.y() + 40), at(tl.x(), 700));
  EXPECT_TRUE(fit.ok) << fit.why;
  EXPECT_LT(
      worstOffPx(fit, f.cornerW(0).normalized(), f.cornerW(1).normalized(), sampler.radPerPx()),
      0.2);
  EXPECT_EQ(GreatCircleFitOptions{}.check(), "");
  GreatCircleFitOptions bad;
  bad.searchPx = 0;
  EXPECT_NE(bad.check(), "");
}

TEST(GreatCircleEdge, SnapsOnAPanoramaAsOnAFrame) {
  constexpr int kW = 1024, kH = 512;
  const Facade f;
  cv::Mat img(kH, kW, CV_8UC1);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      int dark = 0;
      for (int k = 0; k < 16; ++k) {
        const Vec2 px(u - 0.375 + 0.25 * (k % 4), v - 0.375 + 0.25 * (k / 4));
        dark += f.dark(Panorama::directionFromPixel(px, kW, kH));
      }
      img.at<uint8_t>(v, u) = static_cast<uint8_t>(210 - 150 * dark / 16);
    }
  }
  const PanoramaSampler sampler(img);
  EXPECT_NEAR(sampler.radPerPx(), 2 * kPi / kW, 1e-15);
  auto off = [&](int i, const Vec2& px) {
    return Panorama::directionFromPixel(Panorama::pixelFromDirection(f.cornerW(i), kW, kH) + px, kW,
                                        kH);
  };
  // The roof line, clicked 1.5 px low at both ends.
  const GreatCircleFit fit = fitGreatCircleEdge(sampler, off(1, {0.8, 1.5}), off(2, {-0.8, 1.5}));
  ASSERT_TRUE(fit.ok) << fit.why;
  const double offPx =
      worstOffPx(fit, f.cornerW(1).normalized(), f.cornerW(2).normalized(), sampler.radPerPx());
  EXPECT_LT(offPx, 0.1);
  std::printf("panorama, roof line: %d/%d edge points, edge off %.3f px\n", fit.inliers, fit.tried,
              offPx);
}

}  // namespace
}  // namespace vantage
