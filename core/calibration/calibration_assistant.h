// Beyond the paper: theta_SV (which one aligned view cannot observe, paper 5.2) and
// optionally the whole mounting R_VS and theta_TW, estimated by least squares from
// correspondences collected at several head orientations.
//
// A correspondence is a scene point seen at a pixel while the sensor read R_ST. The point's
// world direction from the viewpoint is either known (a wireframe vertex) or unknown and
// estimated with the calibration (a distant landmark seen from several orientations: a
// wrong theta_SV moves its apparent direction as the head pitches and rolls).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/sensor/camera.h"
#include "core/sensor/sensor_calibration.h"

namespace vantage {

struct CalibrationObservation {
  Mat3 R_ST = Mat3::Identity();    // sensor output at the moment of the observation
  Vec2 pixel = Vec2::Zero();       // where the point was seen
  int pointId = 0;                 // observations of one scene point share an id
  std::optional<Vec3> directionW;  // unit direction in W when known; else estimated
  int64_t tNs = 0;                 // time of R_ST, for the tilt error's drift
};

// The sensor's pitch and roll (held to gravity) carry a slowly varying error. The
// calibration absorbed it at the moment of the alignment; its change since then would be
// confounded with theta_SV, so the fit can carry it as nuisance parameters: roll and pitch
// errors piecewise linear in time, zero at referenceTNs, subtracted from the sensor's Euler
// roll and pitch (where the error arises).
struct TiltDriftModel {
  int64_t referenceTNs = 0;      // the alignment's moment (the calibration's R_ST^0)
  double knotSpacingSec = 10.0;  // knots every this many seconds from referenceTNs
  double priorSigmaDeg = 0.2;    // prior 1-sigma of each knot's roll and pitch error
};

enum class CalibrationRefinement {
  kThetaSV,  // theta_SV only; theta_TW follows by eq. (11), so the aligned view stays exact
  kFull,     // phi_SV, psi_SV, theta_SV and theta_TW together
};

struct CalibrationFit {
  bool ok = false;
  std::string why;  // when !ok: e.g. "theta_SV is not observable: all views at pitch 0"
  SensorCalibration calibration;  // the refined calibration (initial's when !ok)
  // Reprojection residuals over all observations with the initial and the fitted values.
  double rmsBeforePx = 0.0, rmsAfterPx = 0.0, maxAfterPx = 0.0;
  double rmsBeforeDeg = 0.0, rmsAfterDeg = 0.0;
  double thetaSVStdDeg = 0.0;  // 1-sigma of theta_SV from the fit's covariance
  int observations = 0;
  int points = 0;
  // Observations rejected as mismatches (Huber loss, then one pass rejecting residuals
  // beyond max(3 px, 5 robust sigma)); the residuals above are over the others.
  int outliers = 0;
  // With a TiltDriftModel: the knots fitted and the largest roll or pitch error at one.
  int tiltKnots = 0;
  double largestTiltDriftDeg = 0.0;
  // Per observation, in the order given: its residual with the fitted values (NaN for a
  // point the fit could not use, infinity behind the camera) and whether it was rejected.
  std::vector<double> residualsPx;
  std::vector<bool> rejected;
};

// The fewest observations a fit accepts.
inline constexpr int kMinCalibrationObservations = 8;

// Gauss-Newton from `initial` over the observations; points with fewer than two
// observations and no known direction are ignored.
CalibrationFit fitCalibration(const CameraIntrinsics& camera, const SensorCalibration& initial,
                              const std::vector<CalibrationObservation>& observations,
                              CalibrationRefinement refinement);
// The same with the tilt error's drift fitted alongside (observations need tNs).
CalibrationFit fitCalibration(const CameraIntrinsics& camera, const SensorCalibration& initial,
                              const std::vector<CalibrationObservation>& observations,
                              CalibrationRefinement refinement, const TiltDriftModel& tiltDrift);

}  // namespace vantage
