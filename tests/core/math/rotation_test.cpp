#include "core/math/rotation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/core/test_random.h"

namespace vantage {
namespace {

const Vec3 kForward(0, 0, -1);  // the camera's viewing direction in its own frame

// Where the camera looks, in world coordinates, when R_VW = R.
Vec3 forwardInWorld(const Mat3& R_VW) { return R_VW.transpose() * kForward; }

TEST(Rotation, PositiveAnglesTurnTheCameraAsDocumented) {
  // Azimuth +90: from looking along -z the camera has turned left, to -x.
  EXPECT_TRUE(forwardInWorld(fromEuler(0, 0, 90)).isApprox(Vec3(-1, 0, 0), 1e-12));
  // Pitch +30: looking up.
  const Vec3 up = forwardInWorld(fromEuler(0, 30, 0));
  EXPECT_NEAR(up.y(), std::sin(degToRad(30)), 1e-12);
  // Roll +20: the camera's x axis rises (counter-clockwise seen from behind).
  const Vec3 right = fromEuler(20, 0, 0).transpose() * Vec3(1, 0, 0);
  EXPECT_NEAR(right.y(), std::sin(degToRad(20)), 1e-12);
  // Passive: a world point straight ahead of a camera turned left appears on its right.
  const Vec3 pointAhead(0, 0, -1);
  EXPECT_GT((fromEuler(0, 0, 10) * pointAhead).x(), 0.0);
}

TEST(Rotation, ElementaryRotationsAreProperAndCompose) {
  test::Random r(1);
  for (int i = 0; i < 200; ++i) {
    const double a = r.uniform(-400, 400), b = r.uniform(-400, 400);
    for (auto R : {Rx, Ry, Rz}) {
      EXPECT_NEAR(R(a).determinant(), 1.0, 1e-12);
      EXPECT_TRUE((R(a) * R(b)).isApprox(R(a + b), 1e-12));
      EXPECT_TRUE(R(a).transpose().isApprox(R(-a), 1e-12));
    }
  }
}

TEST(Rotation, EulerComposeDecomposeRoundTrip) {
  test::Random r(2);
  for (int i = 0; i < 5000; ++i) {
    const EulerZXY e = r.euler(89.999);
    const EulerZXY back = toEuler(fromEuler(e));
    EXPECT_NEAR(angleDiffDeg(back.rollDeg, e.rollDeg), 0.0, 1e-7) << i;
    EXPECT_NEAR(back.pitchDeg, e.pitchDeg, 1e-9) << i;
    EXPECT_NEAR(angleDiffDeg(back.azimuthDeg, e.azimuthDeg), 0.0, 1e-7) << i;
  }
}

TEST(Rotation, DecomposeComposeRoundTripOverAllRotations) {
  test::Random r(3);
  for (int i = 0; i < 5000; ++i) {
    const Mat3 R = r.rotation();
    const EulerZXY e = toEuler(R);
    EXPECT_GE(e.pitchDeg, -90.0);
    EXPECT_LE(e.pitchDeg, 90.0);
    EXPECT_GT(e.rollDeg, -180.0);
    EXPECT_LE(e.azimuthDeg, 180.0);
    EXPECT_TRUE(fromEuler(e).isApprox(R, 1e-12)) << i;
  }
}

TEST(Rotation, GimbalLockReportsZeroRollAndKeepsTheMatrix) {
  test::Random r(4);
  for (double pitch : {90.0, -90.0}) {
    for (int i = 0; i < 500; ++i) {
      const Mat3 R = fromEuler(r.uniform(-180, 180), pitch, r.uniform(-180, 180));
      const EulerZXY e = toEuler(R);
      EXPECT_EQ(e.rollDeg, 0.0);
      EXPECT_NEAR(e.pitchDeg, pitch, 1e-6);
      EXPECT_TRUE(fromEuler(e).isApprox(R, 1e-12));
    }
  }
  // At pitch +90 only roll - azimuth is defined: (30, 90, 10) is (0, 90, -20).
  const EulerZXY e = toEuler(fromEuler(30, 90, 10));
  EXPECT_NEAR(e.azimuthDeg, -20.0, 1e-9);
  // At pitch -90 roll + azimuth is: (30, -90, 10) is (0, -90, 40).
  EXPECT_NEAR(toEuler(fromEuler(30, -90, 10)).azimuthDeg, 40.0, 1e-9);
}

TEST(Rotation, MatrixQuaternionRoundTrip) {
  test::Random r(5);
  for (int i = 0; i < 5000; ++i) {
    const Mat3 R = r.rotation();
    const Quat q = toQuat(R);
    EXPECT_GE(q.w(), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-14);
    EXPECT_TRUE(toMatrix(q).isApprox(R, 1e-12));
    // The quaternion rotates vectors exactly as the matrix does.
    const Vec3 v(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1));
    EXPECT_TRUE((q * v).isApprox(R * v, 1e-12));
  }
}

TEST(Rotation, OrthonormalizeRecoversTheRotation) {
  test::Random r(6);
  const Mat3 R = r.rotation();
  Mat3 noisy = R;
  noisy(0, 1) += 1e-4;
  noisy(2, 2) -= 2e-4;
  const Mat3 fixed = orthonormalize(noisy);
  EXPECT_NEAR(fixed.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((fixed * fixed.transpose()).isApprox(Mat3::Identity(), 1e-12));
  EXPECT_LT(rotationAngleDeg(fixed, R), 0.02);
}

TEST(Rotation, RotationAngleMeasuresTheRelativeTurn) {
  EXPECT_NEAR(rotationAngleDeg(Ry(10), Ry(-25)), 35.0, 1e-9);
  EXPECT_NEAR(rotationAngleDeg(fromEuler(5, 0, 0), fromEuler(5, 0, 0)), 0.0, 1e-9);
  EXPECT_NEAR(rotationAngleDeg(Rx(170), Rx(-170)), 20.0, 1e-9);
}

TEST(Rotation, AverageOfSymmetricPerturbationsIsTheCentre) {
  test::Random r(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 centre = r.rotation();
    std::vector<Mat3> samples;
    for (int i = 0; i < 10; ++i) {
      const Mat3 d = fromEuler(r.uniform(-3, 3), r.uniform(-3, 3), r.uniform(-3, 3));
      samples.push_back(d * centre);
      samples.push_back(d.transpose() * centre);
    }
    EXPECT_LT(rotationAngleDeg(averageRotations(samples), centre), 0.01) << trial;
  }
}

TEST(Rotation, AverageRotationsHonoursWeightsAndQuaternionSign) {
  const Mat3 a = Ry(0), b = Ry(30);
  EXPECT_LT(rotationAngleDeg(averageRotations({a, b}), Ry(15)), 1e-9);
  EXPECT_LT(rotationAngleDeg(averageRotations({a, b}, {1.0, 0.0}), a), 1e-9);
  // Around 180 deg the two quaternions have opposite signs; the mean must not collapse.
  EXPECT_LT(rotationAngleDeg(averageRotations({Ry(175), Ry(-175)}), Ry(180)), 1e-9);
}

TEST(Rotation, AverageAnglesIsWrapAroundSafe) {
  EXPECT_NEAR(std::abs(averageAnglesDeg({179, -179})), 180.0, 1e-9);
  EXPECT_NEAR(averageAnglesDeg({350, 10}), 0.0, 1e-9);
  EXPECT_NEAR(averageAnglesDeg({-170, 160, 170}), 173.3333, 0.05);
  EXPECT_NEAR(averageAnglesDeg({10, 20, 30}), 20.0, 1e-9);
  EXPECT_EQ(averageAnglesDeg({0, 180}), 0.0);
}

TEST(Rotation, WrapDegRange) {
  EXPECT_EQ(wrapDeg(180.0), 180.0);
  EXPECT_EQ(wrapDeg(-180.0), 180.0);
  EXPECT_NEAR(wrapDeg(540.5), 180.5 - 360.0, 1e-12);
  EXPECT_NEAR(wrapDeg(-721.0), -1.0, 1e-12);
  EXPECT_NEAR(angleDiffDeg(-179, 179), 2.0, 1e-12);
}

}  // namespace
}  // namespace vantage
