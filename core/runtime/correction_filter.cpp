#include "core/runtime/correction_filter.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/math/rotation.h"

namespace vantage {

namespace {

double wrapRad(double a) { return degToRad(wrapDeg(radToDeg(a))); }

bool positive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

std::string CorrectionFilterOptions::check() const {
  std::ostringstream err;
  if (!positive(unknownOffsetSigmaDeg))
    err << "unknownOffsetSigmaDeg must be positive, got " << unknownOffsetSigmaDeg;
  else if (!positive(azimuthWalkDegPerSqrtSec) || !positive(tiltWalkDegPerSqrtSec))
    err << "the offsets' random walks must be positive";
  else if (azimuthModel && (!positive(gainSigma) || !positive(rateSigmaDegPerSec)))
    err << "the gain's and the rate's initial sigmas must be positive";
  else if (azimuthModel &&
           (!(gainWalkPerSqrtSec >= 0) || !(rateWalkDegPerSecPerSqrtSec >= 0) ||
            !std::isfinite(gainWalkPerSqrtSec) || !std::isfinite(rateWalkDegPerSecPerSqrtSec)))
    err << "the gain's and the rate's random walks must be finite and not negative";
  else if (!(sensorNoiseDeg >= 0) || !std::isfinite(sensorNoiseDeg))
    err << "sensorNoiseDeg must be finite and not negative, got " << sensorNoiseDeg;
  return err.str();
}

CorrectionFilter::CorrectionFilter(const CorrectionFilterOptions& options) : options_(options) {
  if (const std::string e = options_.check(); !e.empty())
    throw std::invalid_argument("CorrectionFilter: " + e);
  if (options_.azimuthModel) {
    P_(kGain, kGain) = options_.gainSigma * options_.gainSigma;
    P_(kRate, kRate) = std::pow(degToRad(options_.rateSigmaDegPerSec), 2);
  }
  resetOffsets(Eigen::Vector3d::Zero());
}

void CorrectionFilter::resetOffsets(const Eigen::Vector3d& offsetsDeg) {
  for (int i = 0; i < 3; ++i) x_(i) = degToRad(offsetsDeg(i));
  x_(kAzimuth) = wrapRad(x_(kAzimuth));
  P_.topRows<3>().setZero();
  P_.leftCols<3>().setZero();
  P_.topLeftCorner<3, 3>().diagonal().setConstant(
      std::pow(degToRad(options_.unknownOffsetSigmaDeg), 2));
}

void CorrectionFilter::predict(double dtSec, double sensorTurnDeg) {
  if (!(dtSec > 0) || !std::isfinite(dtSec) || !std::isfinite(sensorTurnDeg)) return;
  const double turnRad = degToRad(sensorTurnDeg);
  Covariance F = Covariance::Identity();
  if (options_.azimuthModel) {
    F(kAzimuth, kGain) = turnRad;
    F(kAzimuth, kRate) = dtSec;
  }
  x_ = F * x_;
  x_(kAzimuth) = wrapRad(x_(kAzimuth));
  const double az = degToRad(options_.azimuthWalkDegPerSqrtSec);
  const double tilt = degToRad(options_.tiltWalkDegPerSqrtSec);
  State q = State::Zero();
  q << tilt * tilt, tilt * tilt, az * az, 0.0, 0.0;
  if (options_.azimuthModel) {
    q(kGain) = options_.gainWalkPerSqrtSec * options_.gainWalkPerSqrtSec;
    q(kRate) = std::pow(degToRad(options_.rateWalkDegPerSecPerSqrtSec), 2);
  }
  P_ = F * P_ * F.transpose();
  P_.diagonal() += q * dtSec;
  capOffsetSigmas();
}

void CorrectionFilter::capOffsetSigmas() {
  // Scaling a row and its column keeps the covariance positive semi-definite, and the
  // correlations with the gain and the rate as they were.
  const double cap = std::pow(degToRad(options_.unknownOffsetSigmaDeg), 2);
  for (int i = 0; i < 3; ++i) {
    if (P_(i, i) <= cap) continue;
    const double s = std::sqrt(cap / P_(i, i));
    P_.row(i) *= s;
    P_.col(i) *= s;
  }
}

Eigen::Vector3d CorrectionFilter::offsetsDeg() const {
  return Eigen::Vector3d(radToDeg(x_(0)), radToDeg(x_(1)), radToDeg(x_(2)));
}

Eigen::Matrix3d CorrectionFilter::offsetCovarianceRad2() const { return P_.topLeftCorner<3, 3>(); }

void CorrectionFilter::conditionOnOffsets(const Eigen::Vector3d& posteriorDeg,
                                          const Eigen::Matrix3d& posteriorCovarianceRad2) {
  const Eigen::Matrix3d prior = P_.topLeftCorner<3, 3>();
  Eigen::Vector3d shift = degToRad(1.0) * posteriorDeg - x_.head<3>();
  shift(2) = wrapRad(shift(2));
  // K = P_x,offsets * P_offsets^-1: how the whole state moves with the offsets.
  const Eigen::Matrix<double, 5, 3> K =
      prior.ldlt().solve(P_.leftCols<3>().transpose()).transpose();
  x_ += K * shift;
  x_(kAzimuth) = wrapRad(x_(kAzimuth));
  P_ -= K * (prior - posteriorCovarianceRad2) * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

Eigen::Matrix3d CorrectionFilter::frameCovarianceRad2() const {
  return P_.topLeftCorner<3, 3>() + sensorNoiseRad2();
}

Eigen::Matrix3d CorrectionFilter::sensorNoiseRad2() const {
  return Eigen::Matrix3d::Identity() * std::pow(degToRad(options_.sensorNoiseDeg), 2);
}

void CorrectionFilter::takeFrame(const Eigen::Vector3d& frameOffsetsDeg,
                                 const Eigen::Matrix3d& informationRad2) {
  takeFrame(frameOffsetsDeg, informationRad2, offsetsDeg(), frameCovarianceRad2());
}

void CorrectionFilter::takeFrame(const Eigen::Vector3d& frameOffsetsDeg,
                                 const Eigen::Matrix3d& informationRad2,
                                 const Eigen::Vector3d& fitPriorDeg,
                                 const Eigen::Matrix3d& fitPriorCovarianceRad2) {
  // Everything relative to the frame's fit x*. At the fit's optimum its matches pull with
  // y = Pf^-1 (x* - xf) (the prior's pull, reversed), xf and Pf the fit's prior. For the
  // state, the sensor's noise N adds to the matches' covariance J^-1:
  // (J^-1 + N)^-1 = (I + J N)^-1 J, and the pull likewise, without inverting J.
  const Eigen::Matrix3d P = P_.topLeftCorner<3, 3>();
  const Eigen::Matrix3d N = sensorNoiseRad2();
  Eigen::Vector3d fitFromPrior = degToRad(1.0) * (frameOffsetsDeg - fitPriorDeg);
  fitFromPrior(2) = wrapRad(fitFromPrior(2));
  const Eigen::Vector3d y = fitPriorCovarianceRad2.ldlt().solve(fitFromPrior);
  Eigen::Vector3d toFit = degToRad(1.0) * frameOffsetsDeg - x_.head<3>();  // x* - x0
  toFit(2) = wrapRad(toFit(2));
  const Eigen::PartialPivLU<Eigen::Matrix3d> damp(Eigen::Matrix3d::Identity() +
                                                  informationRad2 * N);
  Eigen::Matrix3d J = damp.solve(informationRad2);
  J = 0.5 * (J + J.transpose()).eval();
  const Eigen::Matrix3d Pinv = P.inverse();
  const Eigen::Matrix3d posteriorInformation = Pinv + J;
  const Eigen::Matrix3d posteriorCovariance = posteriorInformation.inverse();
  // Posterior mean, relative to x*: the state's pull from x0 and the matches' from x*.
  const Eigen::Vector3d fromFit = posteriorCovariance * (Pinv * (-toFit) + damp.solve(y));
  const Eigen::Vector3d posterior = x_.head<3>() + toFit + fromFit;
  conditionOnOffsets(radToDeg(1.0) * posterior,
                     0.5 * (posteriorCovariance + posteriorCovariance.transpose()));
}

bool CorrectionFilter::observeOffsets(const Eigen::Vector3d& zDeg,
                                      const Eigen::Matrix3d& covarianceRad2, double gateSigma,
                                      double* sigmas) {
  Eigen::Vector3d innovation = degToRad(1.0) * zDeg - x_.head<3>();
  innovation(2) = wrapRad(innovation(2));
  const Eigen::Matrix3d Pf = frameCovarianceRad2();
  const auto S = (Pf + covarianceRad2).ldlt();
  const double d2 = innovation.dot(S.solve(innovation));
  if (sigmas) *sigmas = std::sqrt(std::max(0.0, d2));
  if (!std::isfinite(d2) || d2 > gateSigma * gateSigma) return false;
  // The frame's fit of this measurement, as the corrector's would be.
  const Eigen::Vector3d fit = x_.head<3>() + Pf * S.solve(innovation);
  takeFrame(radToDeg(1.0) * fit, covarianceRad2.inverse());
  return true;
}

double CorrectionFilter::gainSigma() const { return std::sqrt(P_(kGain, kGain)); }
double CorrectionFilter::rateDegPerSec() const { return radToDeg(x_(kRate)); }
double CorrectionFilter::rateSigmaDegPerSec() const {
  return radToDeg(std::sqrt(P_(kRate, kRate)));
}

}  // namespace vantage
