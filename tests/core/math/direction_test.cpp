#include "core/math/direction.h"

#include <gtest/gtest.h>

#include "tests/core/test_random.h"

namespace vantage {
namespace {

// A camera at Euler azimuth theta and pitch psi (any roll) looks along the world direction
// R_VW^T (0, 0, -1): its azimuth and elevation are theta and psi (docs/conventions.md).
TEST(Direction, TheViewDirectionOfACameraHasItsAzimuthAndPitch) {
  test::Random random(7);
  for (int i = 0; i < 5000; ++i) {
    const EulerZXY e = random.euler(89.0);
    const Mat3 R_VW = fromEuler(e);
    const Vec3 lookW = R_VW.transpose() * Vec3(0, 0, -1);
    const double scale = random.uniform(0.01, 100.0);  // any length
    EXPECT_NEAR(angleDiffDeg(directionAzimuthDeg(scale * lookW), e.azimuthDeg), 0.0, 1e-9);
    EXPECT_NEAR(directionElevationDeg(scale * lookW), e.pitchDeg, 1e-9);
  }
}

TEST(Direction, RangesAndPoles) {
  EXPECT_DOUBLE_EQ(directionAzimuthDeg(Vec3(0, 0, -1)), 0.0);
  EXPECT_DOUBLE_EQ(directionAzimuthDeg(Vec3(-1, 0, 0)), 90.0);  // turned left
  EXPECT_DOUBLE_EQ(directionAzimuthDeg(Vec3(0, 0, 1)), 180.0);  // (-180, 180]
  EXPECT_DOUBLE_EQ(directionElevationDeg(Vec3(0, 2, 0)), 90.0);
  EXPECT_DOUBLE_EQ(directionElevationDeg(Vec3(0, -0.5, 0)), -90.0);
}

}  // namespace
}  // namespace vantage
