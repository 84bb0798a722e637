#include "core/vision/wireframe_alignment.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace vantage {
namespace {

// A dark left half and a bright right half, the step at column edgeU (area-weighted in the
// pixel it crosses).
cv::Mat stepImage(int width, int height, double edgeU) {
  cv::Mat img(height, width, CV_8UC1);
  for (int x = 0; x < width; ++x) {
    const double bright = std::clamp(x + 0.5 - edgeU, 0.0, 1.0);
    img.col(x).setTo(static_cast<int>(50 + 150 * bright + 0.5));
  }
  return img;
}

// A vertical world segment seen at image column u.
Wireframe verticalAt(const PinholeCamera& camera, double u) {
  return {
      "v",
      {{camera.backProject(Vec2(u, 60.0)) * 100.0, camera.backProject(Vec2(u, 420.0)) * 100.0}}};
}

TEST(WireframeAlignment, MeasuresTheDistanceToAKnownEdge) {
  const PinholeCamera camera(CameraIntrinsics::paperCamera());
  const cv::Mat image = stepImage(640, 480, 300.3);
  const Mat3 R = Mat3::Identity();
  for (double drawnU : {300.3, 305.0, 292.0}) {
    int noEdge = -1;
    const auto offsets =
        edgeOffsetsPx(verticalAt(camera, drawnU), camera, R, Vec3::Zero(), image, {}, &noEdge);
    ASSERT_GT(offsets.size(), 60u);
    EXPECT_EQ(noEdge, 0);
    for (double off : offsets) EXPECT_NEAR(off, std::abs(drawnU - 300.3), 0.15) << drawnU;
  }
  // Farther than the search reaches, or over a flat image: no edge, not a wrong one.
  int noEdge = 0;
  EXPECT_TRUE(edgeOffsetsPx(verticalAt(camera, 340.0), camera, R, Vec3::Zero(), image, {}, &noEdge)
                  .empty());
  EXPECT_GT(noEdge, 60);
}

}  // namespace
}  // namespace vantage
