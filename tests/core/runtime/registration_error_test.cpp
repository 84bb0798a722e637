#include "core/runtime/registration_error.h"

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(RegistrationError, ZeroAtTheTruth) {
  const PinholeCamera cam(CameraIntrinsics::paperCamera());
  const Mat3 R = fromEuler(3, -10, 120);
  const RegistrationError e = registrationError(cam, R, R);
  EXPECT_NEAR(e.maxPx, 0.0, 1e-9);
  EXPECT_NEAR(e.maxDeg, 0.0, 1e-6);
}

TEST(RegistrationError, AnAzimuthErrorShowsAtItsSizeInDegreesAndPixels) {
  const PinholeCamera cam(CameraIntrinsics::paperCamera());
  const Mat3 truth = fromEuler(0, 0, 40);
  const RegistrationError e = registrationError(cam, truth * Ry(1.0), truth);
  // Every check point is off by 1 deg of turn about the vertical; points above or below
  // the horizon by slightly less.
  EXPECT_LE(e.maxDeg, 1.0 + 1e-9);
  EXPECT_GT(e.meanDeg, 0.95);
  // About fx * tan(1 deg) = 11.7 px near the centre, more towards the edges.
  EXPECT_GT(e.meanPx, 11.0);
  EXPECT_LT(e.meanPx, 14.0);
  // Symmetric: the sign of the error does not matter.
  EXPECT_NEAR(registrationError(cam, truth * Ry(-1.0), truth).meanDeg, e.meanDeg, 1e-6);
}

TEST(RegistrationError, PointsDrawnBehindTheCameraCountAsLarge) {
  const PinholeCamera cam(CameraIntrinsics::paperCamera());
  const RegistrationError e = registrationError(cam, Ry(180), Ry(0));
  EXPECT_GE(e.maxPx, 320.0);
  EXPECT_NEAR(e.maxDeg, 180.0, 30.0);
}

}  // namespace
}  // namespace vantage
