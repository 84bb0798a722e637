#include "core/math/rotation.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cassert>
#include <cmath>

namespace vantage {

double wrapDeg(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w <= -180.0) w += 360.0;
  if (w > 180.0) w -= 360.0;
  return w;
}

double angleDiffDeg(double aDeg, double bDeg) { return wrapDeg(aDeg - bDeg); }

Mat3 Rx(double angleDeg) {
  const double c = std::cos(degToRad(angleDeg)), s = std::sin(degToRad(angleDeg));
  Mat3 R;
  R << 1, 0, 0, 0, c, s, 0, -s, c;
  return R;
}

Mat3 Ry(double angleDeg) {
  const double c = std::cos(degToRad(angleDeg)), s = std::sin(degToRad(angleDeg));
  Mat3 R;
  R << c, 0, -s, 0, 1, 0, s, 0, c;
  return R;
}

Mat3 Rz(double angleDeg) {
  const double c = std::cos(degToRad(angleDeg)), s = std::sin(degToRad(angleDeg));
  Mat3 R;
  R << c, s, 0, -s, c, 0, 0, 0, 1;
  return R;
}

Mat3 fromEuler(const EulerZXY& e) { return fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg); }

Mat3 fromEuler(double rollDeg, double pitchDeg, double azimuthDeg) {
  return Rz(rollDeg) * Rx(pitchDeg) * Ry(azimuthDeg);
}

EulerZXY toEuler(const Mat3& R) {
  // R = Rz(phi) Rx(psi) Ry(theta) has R(2,1) = -sin(psi), R(2,0) = cos(psi) sin(theta),
  // R(2,2) = cos(psi) cos(theta), R(0,1) = sin(phi) cos(psi), R(1,1) = cos(phi) cos(psi).
  EulerZXY e;
  const double cosPitch = std::hypot(R(0, 1), R(1, 1));
  e.pitchDeg = radToDeg(std::atan2(-R(2, 1), cosPitch));
  // Below this, phi and theta are no longer separable in double precision.
  constexpr double kGimbalLockCos = 1e-12;
  if (cosPitch > kGimbalLockCos) {
    e.azimuthDeg = radToDeg(std::atan2(R(2, 0), R(2, 2)));
    e.rollDeg = radToDeg(std::atan2(R(0, 1), R(1, 1)));
  } else {
    // Row 0 is (cos(phi -+ theta), 0, sin(phi -+ theta)) for pitch +-90: set phi = 0.
    e.rollDeg = 0.0;
    e.azimuthDeg = radToDeg(std::atan2(-R(0, 2), R(0, 0)));
  }
  e.rollDeg = wrapDeg(e.rollDeg);
  e.azimuthDeg = wrapDeg(e.azimuthDeg);
  return e;
}

Quat toQuat(const Mat3& R) {
  Quat q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return q;
}

Mat3 toMatrix(const Quat& q) { return q.normalized().toRotationMatrix(); }

Mat3 orthonormalize(const Mat3& M) {
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

double rotationAngleDeg(const Mat3& Ra, const Mat3& Rb) {
  const Eigen::AngleAxisd aa(Ra.transpose() * Rb);
  return radToDeg(std::abs(aa.angle()));
}

Mat3 averageRotations(const std::vector<Mat3>& rotations, const std::vector<double>& weights) {
  assert(!rotations.empty());
  assert(weights.empty() || weights.size() == rotations.size());
  // The average quaternion is the principal eigenvector of sum w q q^T (sign-invariant).
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (size_t i = 0; i < rotations.size(); ++i) {
    const Quat q = toQuat(rotations[i]);
    const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
    M += (weights.empty() ? 1.0 : weights[i]) * v * v.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(M);
  const Eigen::Vector4d v = eig.eigenvectors().col(3);
  return toMatrix(Quat(v(0), v(1), v(2), v(3)));
}

double averageAnglesDeg(const std::vector<double>& anglesDeg) {
  assert(!anglesDeg.empty());
  double s = 0.0, c = 0.0;
  for (double a : anglesDeg) {
    s += std::sin(degToRad(a));
    c += std::cos(degToRad(a));
  }
  if (std::hypot(s, c) < 1e-12 * static_cast<double>(anglesDeg.size())) return 0.0;
  return wrapDeg(radToDeg(std::atan2(s, c)));
}

}  // namespace vantage
