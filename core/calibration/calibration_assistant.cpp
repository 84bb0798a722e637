#include "core/calibration/calibration_assistant.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace vantage {
namespace {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
using Mat2 = Eigen::Matrix2d;

// Huber threshold on the norm of a 2-D residual: below it least squares, above it the
// influence is bounded, so a mismatched correspondence pulls with a constant force.
constexpr double kHuberPx = 2.0;
// The single outlier pass after the first fit rejects residuals beyond
// max(kRejectMinPx, kRejectSigmas x robust sigma).
constexpr double kRejectMinPx = 3.0;
constexpr double kRejectSigmas = 5.0;
// theta_SV with a larger 1-sigma than this is refused as not observable.
constexpr double kMaxThetaSVStdDeg = 1.0;
constexpr int kMinObservations = kMinCalibrationObservations;
constexpr int kMaxIterations = 60;

double huberWeight(double normPx) { return normPx <= kHuberPx ? 1.0 : kHuberPx / normPx; }
double huberCost(double normPx) {
  return normPx <= kHuberPx ? 0.5 * normPx * normPx : kHuberPx * normPx - 0.5 * kHuberPx * kHuberPx;
}

bool finite(const Mat3& m) { return m.allFinite(); }

// An unknown direction: a unit vector moved on its tangent plane, re-centred after each step.
struct PointState {
  Vec3 d = Vec3(0, 0, -1);
  Vec3 e1 = Vec3::UnitX(), e2 = Vec3::UnitY();
  bool known = false;
  void setDirection(const Vec3& dir) {
    d = dir.normalized();
    const Vec3 helper = std::abs(d.y()) < 0.9 ? Vec3::UnitY() : Vec3::UnitX();
    e1 = d.cross(helper).normalized();
    e2 = d.cross(e1);
  }
  Vec3 moved(const Vec2& ab) const { return d + ab.x() * e1 + ab.y() * e2; }
};

// The calibration unknowns, as increments in degrees from the initial calibration.
struct CalibrationModel {
  SensorCalibration initial;
  CalibrationRefinement refinement;
  bool freeThetaTW = false;  // kFull with known directions; else theta_TW follows eq. (11)
  int tiltParams = 0;        // roll and pitch error per tilt knot, after the calibration's

  int calibrationSize() const {
    if (refinement == CalibrationRefinement::kThetaSV) return 1;
    return freeThetaTW ? 4 : 3;
  }
  int size() const { return calibrationSize() + tiltParams; }
  int thetaSVIndex() const { return refinement == CalibrationRefinement::kThetaSV ? 0 : 2; }

  SensorCalibration apply(const VecX& x) const {
    SensorCalibration c = initial;
    if (x.size() == 0) return c;
    if (refinement == CalibrationRefinement::kThetaSV) {
      c.setThetaSV(initial.thetaSVDeg + x[0]);
      return c;
    }
    c.phiSVDeg = wrapDeg(initial.phiSVDeg + x[0]);
    c.psiSVDeg = wrapDeg(initial.psiSVDeg + x[1]);
    c.setThetaSV(initial.thetaSVDeg + x[2]);  // theta_TW moves with it by eq. (11)...
    if (freeThetaTW) c.thetaTWDeg = wrapDeg(c.thetaTWDeg + x[3]);  // ...and departs from it
    return c;
  }
};

// An observation's tilt error: the hat functions of the two knots around its time.
struct TiltBasis {
  EulerZXY sensor;          // the sensor's reading as Euler angles
  int index[2] = {-1, -1};  // roll parameter of each knot (pitch follows); -1: zero
  double weight[2] = {0.0, 0.0};
};

struct Problem {
  const PinholeCamera& camera;
  const std::vector<CalibrationObservation>& obs;
  std::vector<TiltBasis> tilt;  // per observation; empty without the drift model
  double tiltPriorSigmaDeg = 1.0;
  std::vector<int> pointOf;  // observation -> dense point index
  std::vector<PointState> points;
  std::vector<bool> inlier;  // observations taking part
  CalibrationModel model;
  bool fitCalibration = true;  // false: only the unknown directions move
};

struct Residual {
  bool valid = false;
  Vec2 r = Vec2::Zero();  // predicted minus observed, px
};

Residual residualOf(const PinholeCamera& camera, const Mat3& R_VS, const Mat3& R_TW,
                    const Mat3& R_ST, const CalibrationObservation& o, const Vec3& directionW) {
  const Projection p = camera.project(R_VS * R_ST * R_TW * directionW);
  if (p.status == ProjectionStatus::kBehindCamera) return {};
  return {true, p.pixel - o.pixel};
}

// The tilt error (roll, pitch) at observation k, degrees.
Vec2 tiltErrorOf(const Problem& pb, size_t k, const VecX& x) {
  Vec2 e = Vec2::Zero();
  if (pb.tilt.empty() || x.size() < pb.model.size()) return e;
  const TiltBasis& b = pb.tilt[k];
  for (int i = 0; i < 2; ++i)
    if (b.index[i] >= 0) e += b.weight[i] * x.segment<2>(b.index[i]);
  return e;
}

// The sensor's reading with the tilt error removed, as the sensor model adds it.
Mat3 sensorWithTilt(const Problem& pb, size_t k, const Vec2& tiltErrorDeg) {
  if (pb.tilt.empty()) return pb.obs[k].R_ST;
  const EulerZXY& e = pb.tilt[k].sensor;
  return fromEuler(e.rollDeg - tiltErrorDeg.x(), e.pitchDeg - tiltErrorDeg.y(), e.azimuthDeg);
}

Mat3 sensorOf(const Problem& pb, size_t k, const VecX& x) {
  return sensorWithTilt(pb, k, tiltErrorOf(pb, k, x));
}

// 0.5 |x / sigma|^2 over the tilt parameters: keeps knots with few observations near zero.
double tiltPriorCost(const Problem& pb, const VecX& x) {
  if (pb.model.tiltParams == 0 || x.size() < pb.model.size()) return 0.0;
  return 0.5 * (x.tail(pb.model.tiltParams) / pb.tiltPriorSigmaDeg).squaredNorm();
}

struct Evaluation {
  double robustCost = 0.0;
  double sumSquares = 0.0;
  int valid = 0;
  int invalid = 0;
};

Evaluation evaluate(const Problem& pb, const VecX& xc) {
  const SensorCalibration c = pb.model.apply(xc);
  const Mat3 R_VS = c.R_VS(), R_TW = c.R_TW();
  Evaluation e;
  e.robustCost = tiltPriorCost(pb, xc);
  for (size_t k = 0; k < pb.obs.size(); ++k) {
    if (!pb.inlier[k]) continue;
    const Residual res = residualOf(pb.camera, R_VS, R_TW, sensorOf(pb, k, xc), pb.obs[k],
                                    pb.points[pb.pointOf[k]].d);
    if (!res.valid) {
      ++e.invalid;
      continue;
    }
    const double n = res.r.norm();
    e.robustCost += huberCost(n);
    e.sumSquares += n * n;
    ++e.valid;
  }
  return e;
}

// The normal equations with the directions eliminated (Schur complement): each unknown
// direction couples only to the calibration, so its 2x2 block inverts on its own.
struct Normal {
  MatX A;                                       // calibration block
  VecX bc;                                      // calibration gradient
  std::vector<Mat2> D;                          // per point
  std::vector<Eigen::Matrix<double, -1, 2>> B;  // calibration x point
  std::vector<Vec2> bp;
};

Normal buildNormal(const Problem& pb, const VecX& xc) {
  const int nc = pb.fitCalibration ? pb.model.size() : 0;
  Normal ne;
  ne.A = MatX::Zero(nc, nc);
  ne.bc = VecX::Zero(nc);
  ne.D.assign(pb.points.size(), Mat2::Zero());
  ne.B.assign(pb.points.size(), Eigen::Matrix<double, -1, 2>::Zero(nc, 2));
  ne.bp.assign(pb.points.size(), Vec2::Zero());

  const SensorCalibration c = pb.model.apply(xc);
  const Mat3 R_VS = c.R_VS(), R_TW = c.R_TW();
  // Central differences: the camera model includes distortion, and the calibration
  // enters through Euler angles; steps in degrees and in radians of the tangent plane.
  constexpr double kStepDeg = 1e-4, kStepRad = 1e-6;
  const int ncal = nc > 0 ? pb.model.calibrationSize() : 0;
  std::vector<std::pair<Mat3, Mat3>> plus(ncal), minus(ncal);
  for (int i = 0; i < ncal; ++i) {
    VecX xp = xc, xm = xc;
    xp[i] += kStepDeg;
    xm[i] -= kStepDeg;
    const SensorCalibration cp = pb.model.apply(xp), cm = pb.model.apply(xm);
    plus[i] = {cp.R_VS(), cp.R_TW()};
    minus[i] = {cm.R_VS(), cm.R_TW()};
  }

  for (size_t k = 0; k < pb.obs.size(); ++k) {
    if (!pb.inlier[k]) continue;
    const CalibrationObservation& o = pb.obs[k];
    const int j = pb.pointOf[k];
    const PointState& pt = pb.points[j];
    const Vec2 tiltDeg = tiltErrorOf(pb, k, xc);
    const Mat3 R_ST = sensorWithTilt(pb, k, tiltDeg);
    const Residual res = residualOf(pb.camera, R_VS, R_TW, R_ST, o, pt.d);
    if (!res.valid) continue;
    Eigen::Matrix<double, 2, -1> Jc = Eigen::Matrix<double, 2, -1>::Zero(2, nc);
    bool ok = true;
    for (int i = 0; i < ncal && ok; ++i) {
      const Residual rp = residualOf(pb.camera, plus[i].first, plus[i].second, R_ST, o, pt.d);
      const Residual rm = residualOf(pb.camera, minus[i].first, minus[i].second, R_ST, o, pt.d);
      ok = rp.valid && rm.valid;
      Jc.col(i) = (rp.r - rm.r) / (2 * kStepDeg);
    }
    // The tilt knots enter through the observation's roll and pitch error, weighted by
    // their hat functions.
    for (int axis = 0; axis < 2 && ok && nc > ncal; ++axis) {
      Vec2 step = Vec2::Zero();
      step[axis] = kStepDeg;
      const Residual rp =
          residualOf(pb.camera, R_VS, R_TW, sensorWithTilt(pb, k, tiltDeg + step), o, pt.d);
      const Residual rm =
          residualOf(pb.camera, R_VS, R_TW, sensorWithTilt(pb, k, tiltDeg - step), o, pt.d);
      ok = rp.valid && rm.valid;
      const Vec2 d = (rp.r - rm.r) / (2 * kStepDeg);
      const TiltBasis& b = pb.tilt[k];
      for (int i = 0; i < 2; ++i)
        if (b.index[i] >= 0) Jc.col(b.index[i] + axis) += b.weight[i] * d;
    }
    Mat2 Jp = Mat2::Zero();
    for (int i = 0; i < 2 && ok && !pt.known; ++i) {
      Vec2 step = Vec2::Zero();
      step[i] = kStepRad;
      const Residual rp = residualOf(pb.camera, R_VS, R_TW, R_ST, o, pt.moved(step));
      const Residual rm = residualOf(pb.camera, R_VS, R_TW, R_ST, o, pt.moved(-step));
      ok = rp.valid && rm.valid;
      Jp.col(i) = (rp.r - rm.r) / (2 * kStepRad);
    }
    if (!ok) continue;
    const double w = huberWeight(res.r.norm());
    if (nc > 0) {
      ne.A += w * Jc.transpose() * Jc;
      ne.bc += w * Jc.transpose() * res.r;
    }
    if (!pt.known) {
      ne.D[j] += w * Jp.transpose() * Jp;
      ne.bp[j] += w * Jp.transpose() * res.r;
      if (nc > 0) ne.B[j] += w * Jc.transpose() * Jp;
    }
  }
  if (nc > ncal) {
    const double inv = 1.0 / (pb.tiltPriorSigmaDeg * pb.tiltPriorSigmaDeg);
    ne.A.diagonal().tail(nc - ncal).array() += inv;
    ne.bc.tail(nc - ncal) += inv * xc.tail(nc - ncal);
  }
  return ne;
}

// The reduced calibration matrix S = A - sum B D^-1 B^T for damping lambda.
MatX reducedMatrix(const Problem& pb, const Normal& ne, double lambda, VecX* rhs) {
  const int nc = static_cast<int>(ne.A.rows());
  MatX S = ne.A;
  S.diagonal() *= 1.0 + lambda;
  if (rhs) *rhs = ne.bc;
  for (size_t j = 0; j < pb.points.size(); ++j) {
    if (pb.points[j].known || nc == 0) continue;
    Mat2 D = ne.D[j];
    D.diagonal() *= 1.0 + lambda;
    D.diagonal().array() += 1e-12;
    const Mat2 Dinv = D.inverse();
    S -= ne.B[j] * Dinv * ne.B[j].transpose();
    if (rhs) *rhs -= ne.B[j] * Dinv * ne.bp[j];
  }
  return S;
}

// Levenberg-Marquardt on the Huber cost; the weights are re-computed at every linearisation.
VecX solve(Problem& pb, VecX xc) {
  const int nc = pb.fitCalibration ? pb.model.size() : 0;
  double lambda = 1e-4;
  Evaluation cur = evaluate(pb, xc);
  for (int it = 0; it < kMaxIterations; ++it) {
    const Normal ne = buildNormal(pb, xc);
    bool improved = false;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      VecX rhs;
      VecX dxc = VecX::Zero(nc);
      if (nc > 0) {
        const MatX S = reducedMatrix(pb, ne, lambda, &rhs);
        const Eigen::LDLT<MatX> ldlt(S + 1e-12 * MatX::Identity(nc, nc));
        dxc = -ldlt.solve(rhs);
        if (!dxc.allFinite()) dxc.setZero();
      }
      std::vector<PointState> saved = pb.points;
      double stepNorm = dxc.norm();
      for (size_t j = 0; j < pb.points.size(); ++j) {
        PointState& p = pb.points[j];
        if (p.known) continue;
        Mat2 D = ne.D[j];
        D.diagonal() *= 1.0 + lambda;
        D.diagonal().array() += 1e-12;
        Vec2 g = ne.bp[j];
        if (nc > 0) g += ne.B[j].transpose() * dxc;
        const Vec2 dp = -D.inverse() * g;
        if (!dp.allFinite()) continue;
        p.setDirection(p.moved(dp));
        stepNorm = std::max(stepNorm, radToDeg(dp.norm()));
      }
      const VecX xNew = xc + dxc;
      const Evaluation next = evaluate(pb, xNew);
      if (next.valid >= cur.valid && next.robustCost <= cur.robustCost) {
        const double gain = cur.robustCost - next.robustCost;
        xc = xNew;
        cur = next;
        lambda = std::max(lambda * 0.1, 1e-9);
        improved = true;
        if (gain <= 1e-12 * std::max(1.0, cur.robustCost) || stepNorm < 1e-9) return xc;
      } else {
        pb.points = saved;
        lambda *= 10.0;
      }
    }
    if (!improved) break;  // no step lowers the cost: at the minimum to numerical precision
  }
  return xc;
}

struct Residuals {
  double rmsPx = 0, maxPx = 0, rmsDeg = 0;
  int count = 0;
  std::vector<double> normPx;  // per observation, NaN where not evaluated
};

Residuals residualsOf(const Problem& pb, const VecX& xc) {
  const SensorCalibration c = pb.model.apply(xc);
  const Mat3 R_VS = c.R_VS(), R_TW = c.R_TW();
  Residuals out;
  out.normPx.assign(pb.obs.size(), std::numeric_limits<double>::quiet_NaN());
  double sumPx = 0, sumDeg = 0;
  for (size_t k = 0; k < pb.obs.size(); ++k) {
    const CalibrationObservation& o = pb.obs[k];
    if (pb.pointOf[k] < 0) continue;
    const Vec3 d = pb.points[pb.pointOf[k]].d;
    const Mat3 R_ST = sensorOf(pb, k, xc);
    const Residual res = residualOf(pb.camera, R_VS, R_TW, R_ST, o, d);
    if (!res.valid) {
      out.normPx[k] = std::numeric_limits<double>::infinity();
      continue;
    }
    out.normPx[k] = res.r.norm();
    if (!pb.inlier[k]) continue;
    const Mat3 R_VW = R_VS * R_ST * R_TW;
    const Vec3 seen = R_VW.transpose() * pb.camera.backProject(o.pixel);
    const double angleDeg = radToDeg(std::atan2(seen.cross(d).norm(), seen.dot(d)));
    sumPx += res.r.squaredNorm();
    sumDeg += angleDeg * angleDeg;
    out.maxPx = std::max(out.maxPx, res.r.norm());
    ++out.count;
  }
  if (out.count > 0) {
    out.rmsPx = std::sqrt(sumPx / out.count);
    out.rmsDeg = std::sqrt(sumDeg / out.count);
  }
  return out;
}

// Drops points without a known direction that no longer have two observations.
int markUsablePoints(Problem& pb) {
  std::vector<int> count(pb.points.size(), 0);
  for (size_t k = 0; k < pb.obs.size(); ++k)
    if (pb.inlier[k]) ++count[pb.pointOf[k]];
  int usable = 0;
  for (size_t k = 0; k < pb.obs.size(); ++k) {
    const int j = pb.pointOf[k];
    if (!pb.inlier[k]) continue;
    if (!pb.points[j].known && count[j] < 2)
      pb.inlier[k] = false;
    else
      ++usable;
  }
  return usable;
}

// Largest tilt of the views: the angle between the camera's up and the world's up.
double largestTiltDeg(const Problem& pb, const SensorCalibration& c) {
  double worst = 0;
  for (size_t k = 0; k < pb.obs.size(); ++k) {
    if (!pb.inlier[k]) continue;
    const Vec3 upInCamera = c.viewFromSensor(pb.obs[k].R_ST) * Vec3::UnitY();
    worst = std::max(worst, radToDeg(std::acos(std::clamp(upInCamera.y(), -1.0, 1.0))));
  }
  return worst;
}

std::string fmt(double v, int precision = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

// Knots every knotSpacingSec from the reference over the observations' times; the one at the
// reference is held at zero. Returns why the model cannot be set up, or "".
std::string setUpTiltDrift(Problem& pb, const TiltDriftModel& m) {
  if (!(m.knotSpacingSec > 0) || !std::isfinite(m.knotSpacingSec))
    return "the tilt drift's knot spacing must be positive, got " + fmt(m.knotSpacingSec);
  if (!(m.priorSigmaDeg > 0) || !std::isfinite(m.priorSigmaDeg))
    return "the tilt drift's prior sigma must be positive, got " + fmt(m.priorSigmaDeg);
  pb.tiltPriorSigmaDeg = m.priorSigmaDeg;
  auto knotPosition = [&](int64_t tNs) {
    return static_cast<double>(tNs - m.referenceTNs) * 1e-9 / m.knotSpacingSec;
  };
  int64_t lo = 0, hi = 0;  // knot numbers around all inlier observations
  for (size_t k = 0; k < pb.obs.size(); ++k) {
    if (!pb.inlier[k]) continue;
    const double u = knotPosition(pb.obs[k].tNs);
    lo = std::min<int64_t>(lo, static_cast<int64_t>(std::floor(u)));
    hi = std::max<int64_t>(hi, static_cast<int64_t>(std::ceil(u)));
  }
  if (hi - lo > 10000) return "the observations span too long a time for the tilt drift's knots";
  const int ncal = pb.model.calibrationSize();
  auto indexOf = [&](int64_t knot) {
    if (knot == 0) return -1;
    const int64_t n = knot < 0 ? knot - lo : knot - lo - 1;  // knot 0 has no parameters
    return ncal + 2 * static_cast<int>(n);
  };
  pb.model.tiltParams = 2 * static_cast<int>(hi - lo);
  pb.tilt.assign(pb.obs.size(), TiltBasis{});
  for (size_t k = 0; k < pb.obs.size(); ++k) {
    TiltBasis& b = pb.tilt[k];
    b.sensor = toEuler(pb.obs[k].R_ST);
    const double u = knotPosition(pb.obs[k].tNs);
    const int64_t left = static_cast<int64_t>(std::floor(u));
    const double frac = u - static_cast<double>(left);
    if (left < lo || left + 1 > hi + 1) continue;  // outside (not an inlier)
    b.index[0] = indexOf(left);
    b.weight[0] = 1.0 - frac;
    b.index[1] = left + 1 <= hi ? indexOf(left + 1) : -1;
    b.weight[1] = frac;
  }
  return "";
}

CalibrationFit fitCalibrationWith(const CameraIntrinsics& cameraIntrinsics,
                                  const SensorCalibration& initial,
                                  const std::vector<CalibrationObservation>& observations,
                                  CalibrationRefinement refinement,
                                  const TiltDriftModel* tiltDrift) {
  CalibrationFit fit;
  fit.calibration = initial;
  auto refuse = [&](std::string why) {
    fit.ok = false;
    fit.why = std::move(why);
    return fit;
  };

  if (const std::string err = cameraIntrinsics.check(); !err.empty())
    return refuse("invalid camera: " + err);
  const double initialAngles[] = {initial.thetaVW0Deg, initial.phiSVDeg, initial.psiSVDeg,
                                  initial.thetaSVDeg, initial.thetaTWDeg};
  for (double a : initialAngles)
    if (!std::isfinite(a)) return refuse("the initial calibration has a non-finite angle");
  for (size_t k = 0; k < observations.size(); ++k) {
    const CalibrationObservation& o = observations[k];
    const std::string where =
        "observation " + std::to_string(k) + " (point " + std::to_string(o.pointId) + ")";
    if (!finite(o.R_ST)) return refuse(where + ": R_ST is not finite");
    if (std::abs(o.R_ST.determinant() - 1.0) > 1e-3 ||
        !(o.R_ST * o.R_ST.transpose()).isApprox(Mat3::Identity(), 1e-3))
      return refuse(where + ": R_ST is not a rotation");
    if (!o.pixel.allFinite()) return refuse(where + ": the pixel is not finite");
    if (o.directionW && (!o.directionW->allFinite() || o.directionW->norm() < 1e-9))
      return refuse(where + ": the known direction is not finite or zero");
  }

  const PinholeCamera camera(cameraIntrinsics);
  Problem pb{camera, observations, {}, 1.0, {}, {}, {}, {initial, refinement, false, 0}, true};
  pb.pointOf.assign(observations.size(), -1);
  pb.inlier.assign(observations.size(), false);
  std::map<int, int> denseOf;
  bool anyKnown = false;
  for (size_t k = 0; k < observations.size(); ++k) {
    const CalibrationObservation& o = observations[k];
    auto [it, inserted] = denseOf.emplace(o.pointId, static_cast<int>(pb.points.size()));
    if (inserted) {
      PointState p;
      if (o.directionW) {
        p.setDirection(*o.directionW);
        p.known = true;
        anyKnown = true;
      } else {
        // The first observation's direction under the initial calibration.
        p.setDirection(initial.viewFromSensor(o.R_ST).transpose() * camera.backProject(o.pixel));
      }
      pb.points.push_back(p);
    } else if (o.directionW && !pb.points[it->second].known) {
      return refuse("point " + std::to_string(o.pointId) +
                    " has a known direction in some observations only");
    }
    pb.pointOf[k] = it->second;
    pb.inlier[k] = true;
  }
  // Without a known direction nothing fixes the world's azimuth but the alignment, so
  // theta_TW then keeps following eq. (11).
  pb.model.freeThetaTW = refinement == CalibrationRefinement::kFull && anyKnown;
  if (tiltDrift) {
    const std::string bad = setUpTiltDrift(pb, *tiltDrift);
    if (!bad.empty()) return refuse(bad);
    fit.tiltKnots = pb.model.tiltParams / 2;
  }

  const int nc = pb.model.size();
  int usable = markUsablePoints(pb);
  int unknownPoints = 0;
  for (const PointState& p : pb.points) unknownPoints += p.known ? 0 : 1;
  if (usable < kMinObservations || 2 * usable < nc + 2 * unknownPoints + 4)
    return refuse("too few observations: " + std::to_string(usable) + " usable of " +
                  std::to_string(observations.size()) + " (points without a known direction need " +
                  "two or more each; at least " + std::to_string(kMinObservations) + " in all)");

  // Residuals before: the initial calibration with the best directions it allows.
  pb.fitCalibration = false;
  solve(pb, VecX::Zero(0));
  pb.fitCalibration = true;
  const VecX zero = VecX::Zero(nc);

  VecX xc = solve(pb, zero);

  // One pass of outlier rejection on the robust fit, then the fit again without them.
  Residuals after = residualsOf(pb, xc);
  fit.rejected.assign(observations.size(), false);
  std::vector<double> norms;
  for (size_t k = 0; k < observations.size(); ++k)
    if (pb.inlier[k] && std::isfinite(after.normPx[k])) norms.push_back(after.normPx[k]);
  if (!norms.empty()) {
    std::nth_element(norms.begin(), norms.begin() + norms.size() / 2, norms.end());
    // The median norm of a 2-D Gaussian residual is 1.1774 sigma.
    const double sigma = norms[norms.size() / 2] / 1.1774;
    const double limit = std::max(kRejectMinPx, kRejectSigmas * sigma);
    for (size_t k = 0; k < observations.size(); ++k)
      if (pb.inlier[k] && !(after.normPx[k] <= limit)) {
        pb.inlier[k] = false;
        fit.rejected[k] = true;
        ++fit.outliers;
      }
    usable = markUsablePoints(pb);
    if (usable < kMinObservations)
      return refuse("too few observations after rejecting " + std::to_string(fit.outliers) +
                    " outliers: " + std::to_string(usable));
    xc = solve(pb, xc);
  }

  // Before, over the same inliers: the initial calibration with its own best directions.
  {
    Problem before = pb;
    before.fitCalibration = false;
    solve(before, VecX::Zero(0));
    const Residuals r0 = residualsOf(before, zero);
    fit.rmsBeforePx = r0.rmsPx;
    fit.rmsBeforeDeg = r0.rmsDeg;
  }
  after = residualsOf(pb, xc);
  fit.residualsPx = after.normPx;
  fit.rmsAfterPx = after.rmsPx;
  fit.maxAfterPx = after.maxPx;
  fit.rmsAfterDeg = after.rmsDeg;
  fit.observations = after.count;
  std::vector<bool> pointUsed(pb.points.size(), false);
  for (size_t k = 0; k < observations.size(); ++k)
    if (pb.inlier[k]) pointUsed[pb.pointOf[k]] = true;
  fit.points = static_cast<int>(std::count(pointUsed.begin(), pointUsed.end(), true));

  // Covariance of the calibration: the reduced normal matrix at the solution, scaled by
  // the residual variance per degree of freedom.
  const Normal ne = buildNormal(pb, xc);
  const MatX S = reducedMatrix(pb, ne, 0.0, nullptr);
  int unknownUsed = 0;
  for (size_t j = 0; j < pb.points.size(); ++j) unknownUsed += pointUsed[j] && !pb.points[j].known;
  const int dof = 2 * after.count - nc - 2 * unknownUsed;
  const Evaluation e = evaluate(pb, xc);
  const double variance = dof > 0 ? e.sumSquares / dof : std::numeric_limits<double>::infinity();
  const Eigen::FullPivLU<MatX> lu(S);
  const int ti = pb.model.thetaSVIndex();
  fit.thetaSVStdDeg = std::numeric_limits<double>::infinity();
  if (lu.isInvertible()) {
    const double c = lu.inverse()(ti, ti);
    if (c > 0 && std::isfinite(c)) fit.thetaSVStdDeg = std::sqrt(c * variance);
  }
  const SensorCalibration fitted = pb.model.apply(xc);
  if (pb.model.tiltParams > 0)
    fit.largestTiltDriftDeg = xc.tail(pb.model.tiltParams).cwiseAbs().maxCoeff();

  if (!(fit.thetaSVStdDeg <= kMaxThetaSVStdDeg)) {
    const double tiltDeg = largestTiltDeg(pb, fitted);
    return refuse("theta_SV is not observable from these views: its 1-sigma would be " +
                  (std::isfinite(fit.thetaSVStdDeg) ? fmt(fit.thetaSVStdDeg) + " deg"
                                                    : std::string("unbounded")) +
                  " (limit " + fmt(kMaxThetaSVStdDeg) + " deg); the views tilt (pitch and roll) " +
                  "at most " + fmt(tiltDeg) + " deg from level: look up and down while turning");
  }
  if (!xc.allFinite()) return refuse("the fit diverged");
  fit.ok = true;
  fit.calibration = fitted;
  return fit;
}

}  // namespace

CalibrationFit fitCalibration(const CameraIntrinsics& camera, const SensorCalibration& initial,
                              const std::vector<CalibrationObservation>& observations,
                              CalibrationRefinement refinement) {
  return fitCalibrationWith(camera, initial, observations, refinement, nullptr);
}

CalibrationFit fitCalibration(const CameraIntrinsics& camera, const SensorCalibration& initial,
                              const std::vector<CalibrationObservation>& observations,
                              CalibrationRefinement refinement, const TiltDriftModel& tiltDrift) {
  return fitCalibrationWith(camera, initial, observations, refinement, &tiltDrift);
}

}  // namespace vantage
