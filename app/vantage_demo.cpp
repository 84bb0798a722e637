// vantage-demo: the sensor calibration of paper section 5 on a synthetic mounted sensor,
// printed as a table. It shows what the operator's two steps recover: the alignment view
// fixes phi_SV and psi_SV, and theta_SV must be tuned because a wrong value only shows
// when looking up or down.
#include <cstdio>
#include <random>

#include "core/camera.h"
#include "core/sensor_calibration.h"

using namespace vantage;

namespace {

double meanGridErrorPx(const SensorCalibration& c, const Mat3& trueR_VS, double trueThetaTW,
                       const Mat3& R_VW, const PinholeCamera& cam) {
  const Mat3 estimated = c.viewFromSensor(sensorReading(trueR_VS, trueThetaTW, R_VW));
  double sum = 0;
  int n = 0;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const Vec2 px(40 + 140.0 * i, 40 + 100.0 * j);
      const Vec3 dirWorld = R_VW.transpose() * cam.backProject(px);
      sum += (cam.project(estimated * dirWorld).pixel - px).norm();
      ++n;
    }
  }
  return sum / n;
}

}  // namespace

int main() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> small(-5, 5);
  const Mat3 trueR_SV = fromEuler(small(rng), small(rng), 20 + small(rng));
  const Mat3 trueR_VS = trueR_SV.transpose();
  const double trueThetaTW = 73.0;
  const EulerZXY sv = toEuler(trueR_SV);
  const PinholeCamera cam(CameraIntrinsics::paperCamera());

  const double thetaVW0 = 30.0;
  const Mat3 R_ST0 = sensorReading(trueR_VS, trueThetaTW, Ry(thetaVW0));
  std::printf("Sensor calibration (paper 5.2), camera 640x480 at 51x39 deg\n");
  std::printf("true mounting: phi_SV %.3f  psi_SV %.3f  theta_SV %.3f  theta_TW %.3f deg\n",
              sv.rollDeg, sv.pitchDeg, sv.azimuthDeg, trueThetaTW);
  std::printf("\n%10s %9s %9s %10s | mean registration error (px) at pitch\n", "theta_SV", "phi_SV",
              "psi_SV", "theta_TW");
  std::printf("%10s %9s %9s %10s |      0     10     20     30     40\n", "", "", "", "");
  for (double dSV : {-3.0, -1.0, 0.0, 1.0, 3.0}) {
    const SensorCalibration c =
        SensorCalibration::fromAlignment(thetaVW0, R_ST0, sv.azimuthDeg + dSV);
    std::printf("%10.3f %9.3f %9.3f %10.3f |", c.thetaSVDeg, c.phiSVDeg, c.psiSVDeg, c.thetaTWDeg);
    for (double pitch : {0.0, 10.0, 20.0, 30.0, 40.0})
      std::printf(" %6.2f",
                  meanGridErrorPx(c, trueR_VS, trueThetaTW, fromEuler(0, pitch, 100), cam));
    std::printf("\n");
  }
  std::printf("\nThe row with the true theta_SV registers at every pitch; the others only at 0.\n");
  return 0;
}
