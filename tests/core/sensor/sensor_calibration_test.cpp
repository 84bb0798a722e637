#include "core/sensor/sensor_calibration.h"

#include <gtest/gtest.h>

#include "core/sensor/camera.h"
#include "tests/core/test_random.h"

namespace vantage {
namespace {

// A mounted sensor with a random true mounting and reference azimuth.
struct TrueMounting {
  Mat3 R_VS;
  double thetaTWDeg;
  EulerZXY sv() const { return toEuler(R_VS.transpose()); }
};

TrueMounting randomMounting(test::Random& r) {
  // Head-mounted sensors sit roughly aligned, but any rotation must work.
  return {r.rotation(), r.uniform(-180, 180)};
}

TEST(SensorCalibration, RecoversMountingFromOneAlignedView) {
  test::Random r(21);
  for (int trial = 0; trial < 2000; ++trial) {
    const TrueMounting truth = randomMounting(r);
    const double thetaVW0 = r.uniform(-180, 180);
    const Mat3 R_ST0 = sensorReading(truth.R_VS, truth.thetaTWDeg, Ry(thetaVW0));

    const EulerZXY sv = truth.sv();
    if (std::abs(sv.pitchDeg) > 89.9) continue;  // roll/azimuth of R_SV not separable there
    const SensorCalibration c = SensorCalibration::fromAlignment(thetaVW0, R_ST0, sv.azimuthDeg);
    EXPECT_NEAR(angleDiffDeg(c.phiSVDeg, sv.rollDeg), 0.0, 1e-9) << trial;
    EXPECT_NEAR(c.psiSVDeg, sv.pitchDeg, 1e-9) << trial;
    EXPECT_NEAR(angleDiffDeg(c.thetaTWDeg, truth.thetaTWDeg), 0.0, 1e-9) << trial;
    EXPECT_TRUE(c.R_VS().isApprox(truth.R_VS, 1e-9)) << trial;

    // Eq. (5) at other orientations gives the truth.
    for (int k = 0; k < 5; ++k) {
      const Mat3 R_VW = r.rotation();
      const Mat3 R_ST = sensorReading(truth.R_VS, truth.thetaTWDeg, R_VW);
      EXPECT_LT(rotationAngleDeg(c.viewFromSensor(R_ST), R_VW), 1e-7) << trial;
    }
  }
}

TEST(SensorCalibration, SetThetaSVMovesThetaTWByEq11AndKeepsTheAlignmentView) {
  test::Random r(22);
  const TrueMounting truth = randomMounting(r);
  const double thetaVW0 = 37.0;
  const Mat3 R_ST0 = sensorReading(truth.R_VS, truth.thetaTWDeg, Ry(thetaVW0));
  SensorCalibration c = SensorCalibration::fromAlignment(thetaVW0, R_ST0, 0.0);
  const double thetaTW0 = c.thetaTWDeg;
  for (double thetaSV : {-20.0, 0.3, 5.0, 179.0}) {
    c.setThetaSV(thetaSV);
    EXPECT_NEAR(angleDiffDeg(c.thetaTWDeg, thetaTW0 + thetaSV), 0.0, 1e-9);
    // Whatever thetaSV is, the view the operator aligned stays registered.
    EXPECT_LT(rotationAngleDeg(c.viewFromSensor(R_ST0), Ry(thetaVW0)), 1e-9);
    EXPECT_LT(rotationAngleDeg(c.sensorFromView(Ry(thetaVW0)), R_ST0), 1e-9);
  }
}

TEST(SensorCalibration, SensorFromViewInvertsEq5) {
  test::Random r(23);
  SensorCalibration c;
  c.phiSVDeg = 1.5;
  c.psiSVDeg = -2.0;
  c.thetaSVDeg = 7.0;
  c.thetaTWDeg = -120.0;
  for (int i = 0; i < 100; ++i) {
    const Mat3 R_VW = r.rotation();
    EXPECT_LT(rotationAngleDeg(c.viewFromSensor(c.sensorFromView(R_VW)), R_VW), 1e-9);
    // The calibration's own forward model is the free function's.
    EXPECT_TRUE(c.sensorFromView(R_VW).isApprox(sensorReading(c.R_VS(), c.thetaTWDeg, R_VW)));
  }
}

// Mean registration error in px over a 5 x 5 grid of check points across the view, when
// the orientation comes from a calibration made with the wrong thetaSV.
double gridErrorPx(const SensorCalibration& wrong, const TrueMounting& truth, const Mat3& R_VW,
                   const PinholeCamera& cam) {
  const Mat3 R_ST = sensorReading(truth.R_VS, truth.thetaTWDeg, R_VW);
  const Mat3 estimated = wrong.viewFromSensor(R_ST);
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const Vec2 pixel(40 + 140.0 * i, 40 + 100.0 * j);
      // The world direction truly seen at this pixel is drawn where the estimate puts it.
      const Vec3 dirWorld = R_VW.transpose() * cam.backProject(pixel);
      sum += (cam.project(estimated * dirWorld).pixel - pixel).norm();
      ++count;
    }
  }
  return sum / count;
}

TEST(SensorCalibration, WrongThetaSVLeavesErrorThatGrowsWithPitch) {
  const PinholeCamera cam(CameraIntrinsics::paperCamera());
  test::Random r(24);
  const TrueMounting truth{fromEuler(2.0, -3.0, 12.0).transpose(), 40.0};
  const double thetaVW0 = 10.0;
  const Mat3 R_ST0 = sensorReading(truth.R_VS, truth.thetaTWDeg, Ry(thetaVW0));
  const double trueThetaSV = truth.sv().azimuthDeg;
  const SensorCalibration wrong =
      SensorCalibration::fromAlignment(thetaVW0, R_ST0, trueThetaSV + 2.0);

  for (int k = 0; k < 20; ++k) {
    const double azimuth = r.uniform(-180, 180);
    // At pitch 0 (any azimuth) a wrong thetaSV is invisible: the operator cannot see it there.
    EXPECT_LT(gridErrorPx(wrong, truth, fromEuler(0, 0, azimuth), cam), 1e-6);
    // Looking up or down it shows, and more the further from the horizon, either way.
    for (double sign : {1.0, -1.0}) {
      double previous = 0.0;
      for (double pitch : {5.0, 15.0, 30.0, 45.0}) {
        const double e = gridErrorPx(wrong, truth, fromEuler(0, sign * pitch, azimuth), cam);
        EXPECT_GT(e, previous) << "pitch " << sign * pitch;
        previous = e;
      }
    }
  }
  // Mostly an image rotation of about 2 deg * sin(pitch): several px at 30 deg pitch.
  EXPECT_GT(gridErrorPx(wrong, truth, fromEuler(0, 30, 0), cam), 3.0);
}

}  // namespace
}  // namespace vantage
