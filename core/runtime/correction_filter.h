// The full mode's estimator of the drift correction (docs/landmarks.md, "The filter"): a
// Kalman filter of the error state
//   x = (roll, pitch, azimuth offsets added to the sensor's Euler angles, rad;
//        azimuth gain g: the correction's azimuth moves by g per radian the sensor turns,
//        minus the sensor's scale-factor error;
//        azimuth rate b, rad/s: minus the sensor's drift rate).
// Between frames the azimuth offset follows the sensor's turn and the time,
//   azimuth' = azimuth + g * sensorTurn + b * dt,
// and every state wanders as a random walk. A frame's offsets are the state's plus the
// sensor's white noise on that reading (sensorNoiseDeg): the frame's fit follows it, the
// state does not, or the noise in the turn would show as a gain of -1. The landmarks measure
// a frame's three offsets only; the gain and the rate are seen through them, each time the
// same sky is matched on either side of a turn or a while apart, and carry the azimuth
// through sectors with no landmark.
#pragma once

#include <Eigen/Core>
#include <string>

namespace vantage {

struct CorrectionFilterOptions {
  // Offsets the filter knows nothing of: 1 deg (1 sigma) each, about the tilt error of a
  // good sensor; no offset's sigma grows past it.
  double unknownOffsetSigmaDeg = 1.0;
  // Random walks of the offsets: what the model leaves out (tilt errors, latency, the
  // landmarks' own errors). The azimuth's is small since the gain and the rate carry it;
  // without them (azimuthModel false) it has to take the scale factor too: 0.3 in the
  // runtime then (CompensatorOptions).
  double azimuthWalkDegPerSqrtSec = 0.03;
  double tiltWalkDegPerSqrtSec = 0.1;
  // The gain and rate states; off, the azimuth offset is a random walk alone.
  bool azimuthModel = true;
  double gainSigma = 0.02;  // initial 1-sigma of g: 2 % of the turn
  double gainWalkPerSqrtSec = 1e-5;
  double rateSigmaDegPerSec = 0.02;  // initial 1-sigma of b: 72 deg/h
  double rateWalkDegPerSecPerSqrtSec = 1e-4;
  // The sensor's white noise on each angle of one reading (1 sigma).
  double sensorNoiseDeg = 0.05;

  // Empty when valid, else what is wrong.
  std::string check() const;
};

class CorrectionFilter {
 public:
  using State = Eigen::Matrix<double, 5, 1>;
  using Covariance = Eigen::Matrix<double, 5, 5>;
  enum Index { kRoll = 0, kPitch = 1, kAzimuth = 2, kGain = 3, kRate = 4 };

  // options.check() must be empty (throws std::invalid_argument otherwise).
  explicit CorrectionFilter(const CorrectionFilterOptions& options = {});

  // The offsets become (rollDeg, pitchDeg, azimuthDeg) and unknown; the gain and the rate
  // keep what was learnt of them (a re-acquisition or an injected offset does not change
  // the sensor).
  void resetOffsets(const Eigen::Vector3d& offsetsDeg);

  // From one frame to the next: dtSec apart, the sensor's azimuth turned by sensorTurnDeg
  // (signed, the shorter way).
  void predict(double dtSec, double sensorTurnDeg);

  // The offsets (roll, pitch, azimuth; deg) and their covariance (rad^2).
  Eigen::Vector3d offsetsDeg() const;
  Eigen::Matrix3d offsetCovarianceRad2() const;
  // The prior of a frame's offsets: offsetsDeg() with the offsets' covariance plus the
  // sensor's noise.
  Eigen::Matrix3d frameCovarianceRad2() const;

  // Takes a frame's fit: its offsets (deg), solved with offsetsDeg() and
  // frameCovarianceRad2() as prior, and the information (rad^-2) its matches alone gave
  // (the fit's normal matrix less the prior's), possibly singular. The state's offsets, and
  // through their correlation the gain and the rate, move by the Kalman update for that
  // measurement with the sensor's noise added.
  void takeFrame(const Eigen::Vector3d& frameOffsetsDeg, const Eigen::Matrix3d& informationRad2);
  // The same for a fit solved with another prior (deg, rad^2), e.g. one that a visual gyro
  // moved: only what the matches added goes into the state.
  void takeFrame(const Eigen::Vector3d& frameOffsetsDeg, const Eigen::Matrix3d& informationRad2,
                 const Eigen::Vector3d& fitPriorDeg, const Eigen::Matrix3d& fitPriorCovarianceRad2);

  // A direct measurement z of a frame's offsets (deg) with covariance (rad^2), taken as a
  // frame (takeFrame) unless its innovation is beyond gateSigma sigmas (a mismatch): then
  // the state is unchanged. The innovation in sigmas goes to *sigmas when given.
  bool observeOffsets(const Eigen::Vector3d& zDeg, const Eigen::Matrix3d& covarianceRad2,
                      double gateSigma, double* sigmas = nullptr);

  double gain() const { return x_(kGain); }
  double gainSigma() const;
  double rateDegPerSec() const;
  double rateSigmaDegPerSec() const;
  const State& state() const { return x_; }
  const Covariance& covariance() const { return P_; }
  const CorrectionFilterOptions& options() const { return options_; }

 private:
  void capOffsetSigmas();
  Eigen::Matrix3d sensorNoiseRad2() const;
  // Takes the offsets' posterior (deg, rad^2); the gain and the rate follow through their
  // correlation with the offsets (the exact Kalman update for a measurement of the offsets).
  void conditionOnOffsets(const Eigen::Vector3d& posteriorDeg,
                          const Eigen::Matrix3d& posteriorCovarianceRad2);

  CorrectionFilterOptions options_;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Zero();
};

}  // namespace vantage
