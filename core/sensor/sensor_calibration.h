// Sensor calibration with a visual cue (paper section 5). The sensor reports R_ST, its
// body frame S in its reference frame T; the viewpoint orientation is (eq. 5)
//   R_VW = R_VS R_ST Ry(theta_TW),
// with R_SV = R_VS^-1 = Rz(phi_SV) Rx(psi_SV) Ry(theta_SV). Degrees throughout.
#pragma once

#include <cstdint>

#include "core/math/rotation.h"

namespace vantage {

struct SensorCalibration {
  double thetaVW0Deg = 0.0;  // the initial pose R_VW^0 = Ry(thetaVW0) the operator aligned to
  double phiSVDeg = 0.0;     // roll of R_SV, eq. (8)
  double psiSVDeg = 0.0;     // pitch of R_SV, eq. (9)
  double thetaSVDeg = 0.0;   // azimuth of R_SV: not observable from one view, tuned by hand
  double thetaTWDeg = 0.0;   // azimuth of T in W, eq. (11)
  // How far the sensor's stamps lag the camera's: the sample stamped t reports the
  // orientation the camera had at t - sensorLatencyMs (estimated from a recording,
  // core/calibration/sensor_latency.h). A frame at t is matched against the sensor at
  // t + sensorLatencyMs.
  double sensorLatencyMs = 0.0;
  // The largest latency a site may carry either way (a wrong clock beyond this is no lag).
  static constexpr double kMaxSensorLatencyMs = 500.0;

  int64_t sensorLatencyNs() const;

  // Calibration from the sensor output R_ST^0 captured while the camera was at
  // Ry(thetaVW0): eqs. (8), (9) and (11) for the given thetaSV.
  static SensorCalibration fromAlignment(double thetaVW0Deg, const Mat3& R_ST0,
                                         double thetaSVDeg = 0.0);

  // The azimuth of R_ST^0 this calibration was made from (eq. 11 solved for it).
  double thetaST0Deg() const;

  // Changes thetaSV and moves thetaTW with it by eq. (11), so the alignment view stays exact.
  void setThetaSV(double newThetaSVDeg);

  Mat3 R_SV() const;
  Mat3 R_VS() const;
  Mat3 R_TW() const;

  // Eq. (5): the viewpoint orientation for a sensor output.
  Mat3 viewFromSensor(const Mat3& R_ST) const;
  // Inverse of eq. (5): what the sensor outputs when the viewpoint is at R_VW.
  Mat3 sensorFromView(const Mat3& R_VW) const;
};

// Forward model of a mounted sensor (what the simulator needs): the sensor output when the
// true mounting is R_VS, the true reference azimuth is thetaTW and the camera is at R_VW.
Mat3 sensorReading(const Mat3& R_VS, double thetaTWDeg, const Mat3& R_VW);

}  // namespace vantage
