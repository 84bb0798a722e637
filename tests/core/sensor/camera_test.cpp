#include "core/sensor/camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include "tests/core/test_random.h"

namespace vantage {
namespace {

using ::testing::HasSubstr;

CameraIntrinsics distortedCamera() {
  CameraIntrinsics k = CameraIntrinsics::paperCamera();
  k.distortion = {-0.28, 0.09, 0.0012, -0.0008, -0.012};  // a typical wide CCD lens
  return k;
}

TEST(Camera, PaperCameraHasItsFieldOfView) {
  const CameraIntrinsics k = CameraIntrinsics::paperCamera();
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_NEAR(k.hfovDeg(), 51.0, 1e-9);
  EXPECT_NEAR(k.vfovDeg(), 39.0, 1e-9);
  EXPECT_NEAR(k.cx, 319.5, 1e-12);
  EXPECT_TRUE(k.check().empty());
  // The edge of the field of view projects onto the image border.
  const PinholeCamera cam(k);
  const Vec3 edge(std::tan(degToRad(25.5)), 0, -1);
  EXPECT_NEAR(cam.project(edge).pixel.x(), 639.5, 1e-9);  // the right edge of pixel 639
}

TEST(Camera, AxesFollowTheConventions) {
  const PinholeCamera cam(CameraIntrinsics::paperCamera());
  const Projection centre = cam.project(Vec3(0, 0, -5));
  ASSERT_TRUE(centre.inImage());
  EXPECT_TRUE(centre.pixel.isApprox(Vec2(319.5, 239.5)));
  // Up in the camera frame is up (smaller v) in the image; right is right.
  EXPECT_LT(cam.project(Vec3(0, 0.1, -1)).pixel.y(), 239.5);
  EXPECT_GT(cam.project(Vec3(0.1, 0, -1)).pixel.x(), 319.5);
}

TEST(Camera, ReportsBehindAndOutside) {
  const PinholeCamera cam(CameraIntrinsics::paperCamera());
  EXPECT_EQ(cam.project(Vec3(0, 0, 1)).status, ProjectionStatus::kBehindCamera);
  EXPECT_EQ(cam.project(Vec3(1, 0, 0)).status, ProjectionStatus::kBehindCamera);
  EXPECT_EQ(cam.project(Vec3(NAN, 0, -1)).status, ProjectionStatus::kOutsideImage);
  EXPECT_EQ(cam.project(Vec3(0, 0, NAN)).status, ProjectionStatus::kBehindCamera);
  const Projection side = cam.project(Vec3(1, 0, -1));  // 45 deg right, FOV is +-25.5
  EXPECT_EQ(side.status, ProjectionStatus::kOutsideImage);
  EXPECT_GT(side.pixel.x(), 640.0);
}

TEST(Camera, RejectsInvalidIntrinsics) {
  CameraIntrinsics k = CameraIntrinsics::paperCamera();
  k.fx = -3;
  EXPECT_NE(k.check().find("fx"), std::string::npos);
  k = CameraIntrinsics::paperCamera();
  k.width = 0;
  EXPECT_NE(k.check().find("image size"), std::string::npos);
  k = CameraIntrinsics::paperCamera();
  k.distortion.k2 = NAN;
  EXPECT_NE(k.check().find("distortion"), std::string::npos);
}

// Finite is not enough: intrinsics from someone else's file must describe a camera.
TEST(Camera, RejectsImplausibleIntrinsics) {
  auto problem = [](auto edit) {
    CameraIntrinsics k = CameraIntrinsics::paperCamera();
    edit(k);
    return k.check();
  };
  EXPECT_EQ(problem([](CameraIntrinsics&) {}), "");
  EXPECT_THAT(problem([](CameraIntrinsics& k) { k.fx = 1e308; }),
              HasSubstr("fx 1e+308 gives a horizontal field of view of "));
  EXPECT_THAT(problem([](CameraIntrinsics& k) { k.fx = 1e308; }),
              HasSubstr("deg for 640 px (expected 1 to 179 deg)"));
  EXPECT_THAT(problem([](CameraIntrinsics& k) { k.fy = 1.96e-14; }),
              HasSubstr("vertical field of view of 180 deg"));
  EXPECT_THAT(CameraIntrinsics::fromFov(640, 480, 180.0).check(),
              HasSubstr("horizontal field of view of 180 deg"));
  EXPECT_EQ(CameraIntrinsics::fromFov(640, 480, 179.0).check(), "");
  EXPECT_THAT(problem([](CameraIntrinsics& k) { k.cx = 1e308; }),
              HasSubstr("principal point (1e+308, 239.5) lies outside the 640x480 image"));
  EXPECT_THAT(problem([](CameraIntrinsics& k) { k.distortion.k1 = 1e10; }),
              HasSubstr("are not a lens's: they scale the image"));
  EXPECT_THAT(problem([](CameraIntrinsics& k) { k.distortion.k1 = -1.5; }),
              HasSubstr("are not a lens's: they fold the image"));
  // A real lens's distortion passes (a wide 640x480 camera with barrel distortion).
  EXPECT_EQ(problem([](CameraIntrinsics& k) {
              k.distortion = Distortion{-0.28, 0.07, 0.0002, -0.0001, 0.0};
            }),
            "");
}

void expectPixelRoundTrip(const CameraIntrinsics& k, unsigned seed) {
  const PinholeCamera cam(k);
  test::Random r(seed);
  for (int i = 0; i < 5000; ++i) {
    const Vec2 p(r.uniform(-0.49, k.width - 0.51), r.uniform(-0.49, k.height - 0.51));
    const Vec3 d = cam.backProject(p);
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    EXPECT_LT(d.z(), 0.0);
    const Projection back = cam.project(d * r.uniform(0.1, 1000));
    ASSERT_TRUE(back.inImage()) << p.transpose();
    EXPECT_LT((back.pixel - p).norm(), 1e-9) << p.transpose();
  }
}

TEST(Camera, PixelRoundTripWithoutDistortion) {
  expectPixelRoundTrip(CameraIntrinsics::paperCamera(), 11);
  expectPixelRoundTrip(CameraIntrinsics::fromFov(1280, 720, 90.0), 12);
}

TEST(Camera, PixelRoundTripWithDistortion) { expectPixelRoundTrip(distortedCamera(), 13); }

TEST(Camera, DirectionRoundTripWithDistortion) {
  const PinholeCamera cam(distortedCamera());
  test::Random r(14);
  for (int i = 0; i < 5000; ++i) {
    const Vec3 d = Vec3(r.uniform(-0.45, 0.45), r.uniform(-0.33, 0.33), -1).normalized();
    const Projection p = cam.project(d);
    ASSERT_NE(p.status, ProjectionStatus::kBehindCamera);
    EXPECT_LT((cam.backProject(p.pixel) - d).norm(), 1e-11);
  }
}

TEST(Camera, ProjectionAgreesWithOpenCv) {
  // OpenCV's camera frame is ours turned by diag(1, -1, -1); its projectPoints is the
  // independent reference for the distortion model.
  const CameraIntrinsics k = distortedCamera();
  const PinholeCamera cam(k);
  test::Random r(15);
  std::vector<cv::Point3d> cvPoints;
  std::vector<Vec3> points;
  for (int i = 0; i < 500; ++i) {
    const Vec3 d(r.uniform(-0.4, 0.4), r.uniform(-0.3, 0.3), -r.uniform(0.5, 3));
    points.push_back(d);
    cvPoints.emplace_back(d.x(), -d.y(), -d.z());
  }
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> dist{k.distortion.k1, k.distortion.k2, k.distortion.p1, k.distortion.p2,
                                 k.distortion.k3};
  std::vector<cv::Point2d> cvPixels;
  cv::projectPoints(cvPoints, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, cvPixels);
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec2 p = cam.project(points[i]).pixel;
    EXPECT_NEAR(p.x(), cvPixels[i].x, 1e-9);
    EXPECT_NEAR(p.y(), cvPixels[i].y, 1e-9);
  }
}

}  // namespace
}  // namespace vantage
