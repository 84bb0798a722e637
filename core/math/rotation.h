// Rotations in the paper's convention (docs/conventions.md): R_BA transforms coordinates
// from frame A to frame B (passive), R = Rz(phi) Rx(psi) Ry(theta), roll about z, pitch
// about x, azimuth about y, y up. Quaternions are Hamilton, (w, x, y, z).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace vantage {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

constexpr double kPi = 3.14159265358979323846;
constexpr double degToRad(double deg) { return deg * (kPi / 180.0); }
constexpr double radToDeg(double rad) { return rad * (180.0 / kPi); }

// Wraps an angle to (-180, 180].
double wrapDeg(double deg);
// Signed smallest difference a - b, wrapped to (-180, 180].
double angleDiffDeg(double aDeg, double bDeg);

// Passive elementary rotations (frame turned by +angle, right-handed about the axis).
Mat3 Rx(double angleDeg);
Mat3 Ry(double angleDeg);
Mat3 Rz(double angleDeg);

// Z-X-Y Euler angles of an orientation, in degrees.
struct EulerZXY {
  double rollDeg = 0.0;     // phi, about z; range (-180, 180]
  double pitchDeg = 0.0;    // psi, about x; range [-90, 90]
  double azimuthDeg = 0.0;  // theta, about y; range (-180, 180]
};

// R = Rz(roll) Rx(pitch) Ry(azimuth).
Mat3 fromEuler(const EulerZXY& e);
Mat3 fromEuler(double rollDeg, double pitchDeg, double azimuthDeg);
// Inverse of fromEuler. At pitch = +-90 deg (gimbal lock) roll is reported as 0 and the
// whole rotation about the vertical goes into azimuth; fromEuler of the result equals R.
EulerZXY toEuler(const Mat3& R);

// Matrix <-> quaternion for the same passive rotation; toQuat returns w >= 0.
Quat toQuat(const Mat3& R);
Mat3 toMatrix(const Quat& q);

// Nearest rotation matrix to M (polar decomposition by SVD), for re-orthonormalising.
Mat3 orthonormalize(const Mat3& M);

// Angle of the rotation R_a^T R_b in degrees: the geodesic distance between orientations.
double rotationAngleDeg(const Mat3& Ra, const Mat3& Rb);

// Chordal L2 mean of rotations (Markley's quaternion average); weights default to equal.
// The input must not be empty.
Mat3 averageRotations(const std::vector<Mat3>& rotations, const std::vector<double>& weights = {});

// Circular mean of angles (wrap-around safe), in (-180, 180]. Returns 0 when the
// resultant vanishes (e.g. {0, 180}); the input must not be empty.
double averageAnglesDeg(const std::vector<double>& anglesDeg);

}  // namespace vantage
