#include "core/sensor/sensor_calibration.h"

#include <cmath>

namespace vantage {

int64_t SensorCalibration::sensorLatencyNs() const {
  return static_cast<int64_t>(std::llround(sensorLatencyMs * 1e6));
}

SensorCalibration SensorCalibration::fromAlignment(double thetaVW0Deg, const Mat3& R_ST0,
                                                   double thetaSVDeg) {
  // Eq. (7) splits into one identity per axis because both sides are Z-X-Y products.
  const EulerZXY st0 = toEuler(R_ST0);
  SensorCalibration c;
  c.thetaVW0Deg = wrapDeg(thetaVW0Deg);
  c.phiSVDeg = st0.rollDeg;   // eq. (8)
  c.psiSVDeg = st0.pitchDeg;  // eq. (9)
  c.thetaSVDeg = wrapDeg(thetaSVDeg);
  c.thetaTWDeg = wrapDeg((thetaVW0Deg - st0.azimuthDeg) + thetaSVDeg);  // eq. (11)
  return c;
}

double SensorCalibration::thetaST0Deg() const {
  return wrapDeg(thetaVW0Deg + thetaSVDeg - thetaTWDeg);
}

void SensorCalibration::setThetaSV(double newThetaSVDeg) {
  const double thetaST0 = thetaST0Deg();
  thetaSVDeg = wrapDeg(newThetaSVDeg);
  thetaTWDeg = wrapDeg((thetaVW0Deg - thetaST0) + thetaSVDeg);  // eq. (11)
}

Mat3 SensorCalibration::R_SV() const { return fromEuler(phiSVDeg, psiSVDeg, thetaSVDeg); }
Mat3 SensorCalibration::R_VS() const { return R_SV().transpose(); }
Mat3 SensorCalibration::R_TW() const { return Ry(thetaTWDeg); }

Mat3 SensorCalibration::viewFromSensor(const Mat3& R_ST) const {
  return R_VS() * R_ST * R_TW();  // eq. (5)
}

Mat3 SensorCalibration::sensorFromView(const Mat3& R_VW) const {
  return R_SV() * R_VW * R_TW().transpose();
}

Mat3 sensorReading(const Mat3& R_VS, double thetaTWDeg, const Mat3& R_VW) {
  return R_VS.transpose() * R_VW * Ry(thetaTWDeg).transpose();
}

}  // namespace vantage
