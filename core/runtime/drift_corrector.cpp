#include "core/runtime/drift_corrector.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace vantage {

namespace {

double median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0)
    m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<long>(mid)));
  return m;
}

// Marks as inliers the values within max(k * 1.4826 * MAD, floor) of the median.
std::vector<bool> robustInliers(const std::vector<double>& values, double k, double floor) {
  std::vector<bool> in(values.size(), true);
  if (values.size() < 3) {
    // Two values cannot outvote each other: keep both only when they agree.
    if (values.size() == 2 && std::abs(values[0] - values[1]) > 2 * floor) in.assign(2, false);
    return in;
  }
  const double med = median(values);
  std::vector<double> dev;
  for (double v : values) dev.push_back(std::abs(v - med));
  const double limit = std::max(k * 1.4826 * median(dev), floor);
  for (size_t i = 0; i < values.size(); ++i) in[i] = std::abs(values[i] - med) <= limit;
  return in;
}

// Marks the landmarks robustInliers left out (their values, at idx in r) as outliers, with
// how far each is from the others' median and the bound it exceeded.
void markOutliers(FrameResult& r, const std::vector<size_t>& idx, const std::vector<double>& values,
                  const std::vector<bool>& in, double k, double floor) {
  if (values.empty()) return;
  double med = 0.5 * (values.front() + values.back()), bound = floor;
  if (values.size() >= 3) {
    med = median(values);
    std::vector<double> dev;
    for (double v : values) dev.push_back(std::abs(v - med));
    bound = std::max(k * 1.4826 * median(dev), floor);
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (in[i]) continue;
    LandmarkObservation& obs = r.landmarks[idx[i]];
    obs.state = ObservationState::kOutlier;
    obs.outlierOffDeg = values[i] - med;
    obs.outlierBoundDeg = bound;
  }
}

// Eq. (2): the rotation about y taking the stored direction P0 to the observed P^0.
double azimuthCorrectionDeg(const Vec3& stored, const Vec3& observed) {
  return radToDeg(std::atan2(observed.z() * stored.x() - observed.x() * stored.z(),
                             observed.x() * stored.x() + observed.z() * stored.z()));
}

double elevationDeg(const Vec3& d) {
  return radToDeg(std::asin(std::clamp(d.normalized().y(), -1.0, 1.0)));
}

// The rotation part (rad) of a 2 x 2 map near a rotation.
double rotationOf(const Eigen::Matrix2d& m) {
  return std::atan2(m(1, 0) - m(0, 1), m(0, 0) + m(1, 1));
}

}  // namespace

std::string CompensatorOptions::check() const {
  std::ostringstream err;
  if (searchHalfWidthPx < 1 || searchHalfHeightPx < 1)
    err << "search window must be at least +-1 px, got +-" << searchHalfWidthPx << " x +-"
        << searchHalfHeightPx;
  else if (minReliable < 1)
    err << "minReliable must be at least 1, got " << minReliable;
  else if (!(maxStepDeg > 0))
    err << "maxStepDeg must be positive, got " << maxStepDeg;
  else if (reacquire &&
           reacquireHalfRangePx < 4 * std::max(searchHalfWidthPx, searchHalfHeightPx) / 2)
    err << "reacquireHalfRangePx must be wider than the search window, got "
        << reacquireHalfRangePx;
  else if (!(match.minSimilarity > -1 && match.minSimilarity < 1))
    err << "minSimilarity must be in (-1, 1), got " << match.minSimilarity;
  else if (!(azimuthWalkDegPerSqrtSec > 0) || !(modelledAzimuthWalkDegPerSqrtSec > 0) ||
           !(tiltWalkDegPerSqrtSec > 0) || !(matchSigmaPx > 0) || !(innovationGateSigma > 0))
    err << "the filter's walks, match sigma and gate must be positive";
  else if (!(landmarkRollSigmaDeg > 0))
    err << "landmarkRollSigmaDeg must be positive, got " << landmarkRollSigmaDeg;
  else if (const std::string f = filterOptions().check(); !f.empty())
    err << f;
  else if (const std::string g = visualGyroOptions.check(); visualGyro && !g.empty())
    err << g;
  return err.str();
}

CorrectionFilterOptions CompensatorOptions::filterOptions() const {
  CorrectionFilterOptions f;
  f.azimuthWalkDegPerSqrtSec =
      azimuthModel ? modelledAzimuthWalkDegPerSqrtSec : azimuthWalkDegPerSqrtSec;
  f.tiltWalkDegPerSqrtSec = tiltWalkDegPerSqrtSec;
  f.azimuthModel = azimuthModel;
  f.gainSigma = gainSigma;
  f.rateSigmaDegPerSec = rateSigmaDegPerSec;
  f.sensorNoiseDeg = sensorNoiseDeg;
  return f;
}

Mat3 DriftCorrection::apply(const Mat3& R_VW_sensor) const {
  const EulerZXY e = toEuler(R_VW_sensor);
  const double followDeg =
      azimuthGain == 0.0 ? 0.0 : azimuthGain * wrapDeg(e.azimuthDeg - referenceSensorAzimuthDeg);
  return fromEuler(e.rollDeg + rollDeg, e.pitchDeg + pitchDeg,
                   e.azimuthDeg + azimuthDeg + followDeg);
}

DriftCorrector::DriftCorrector(const CameraIntrinsics& camera, std::vector<Landmark> landmarks,
                               const CompensatorOptions& options)
    : camera_(camera),
      landmarks_(std::move(landmarks)),
      options_(options),
      filter_(options.filterOptions()) {
  if (options_.mode == CorrectionMode::kFull && options_.visualGyro)
    gyro_.emplace(camera, options_.visualGyroOptions);
  rebuildTracked();
}

void DriftCorrector::rebuildTracked() {
  tracked_.clear();
  for (const Landmark& lm : landmarks_) {
    if (!lm.enabled || lm.tmpl.empty()) continue;
    auto t = TangentFrame::of(lm.directionC0);
    if (!t) continue;
    tracked_.push_back({&lm, *t, {}});
    if (options_.mode == CorrectionMode::kFull && options_.landmarkRoll)
      tracked_.back().rotation = prepareRotationTemplate(lm.tmpl);
  }
}

void DriftCorrector::addLandmark(const Landmark& landmark) {
  landmarks_.push_back(landmark);
  rebuildTracked();  // the vector may have moved
}

void DriftCorrector::setCorrection(const DriftCorrection& c) {
  correction_ = c;
  if (options_.mode != CorrectionMode::kFull) return;
  chainR_.reset();  // the visual gyro's chain would pull it back to the old one
  filter_.resetOffsets(Eigen::Vector3d(c.rollDeg, c.pitchDeg, c.azimuthDeg));
  takeFilterCorrection();
}

void DriftCorrector::takeFilterCorrection() {
  const Eigen::Vector3d x = filter_.offsetsDeg();
  correction_.rollDeg = x(0);
  correction_.pitchDeg = x(1);
  correction_.azimuthDeg = wrapDeg(x(2));
  correction_.azimuthGain = filter_.gain();
  if (lastSensorAzimuthDeg_) correction_.referenceSensorAzimuthDeg = *lastSensorAzimuthDeg_;
}

bool DriftCorrector::observe(const Tracked& t, const cv::Mat& image, const Mat3& R_pred, bool wide,
                             LandmarkObservation& obs) {
  const cv::Mat& tmpl = t.landmark->tmpl;
  obs.id = t.landmark->id;
  const PatchGeometry g = patchGeometry(camera_, t.tangent, R_pred);
  if (!g.valid) return false;
  obs.predictedPx = g.centrePx;
  obs.axes = g.axes;
  obs.wideSearch = wide;
  const int mx = wide ? options_.reacquireHalfRangePx : options_.searchHalfWidthPx;
  const int my = wide ? options_.reacquireHalfRangePx : options_.searchHalfHeightPx;
  obs.targetSize = cv::Size(tmpl.cols + 2 * mx, tmpl.rows + 2 * my);
  if (!camera_.isInside(g.centrePx)) return false;
  if (!sampleAffinePatch(image, g.centrePx, g.axes, obs.targetSize, target_)) return false;
  obs.visible = true;
  obs.match = wide ? matchTemplateWide(target_, tmpl, options_.match)
                   : matchTemplate(target_, tmpl, options_.match);
  obs.reliable = obs.match.reliable;
  if (!obs.reliable) {
    obs.state = obs.match.similarity < options_.match.minSimilarity
                    ? ObservationState::kBelowThreshold
                    : ObservationState::kOnWindowBorder;
    return true;
  }
  obs.state = ObservationState::kTooFew;  // until the update takes it
  // Eq. (1) with the local axes: paper mode keeps the paper's use of u alone.
  Vec2 offset = options_.mode == CorrectionMode::kPaper && !wide ? Vec2(obs.match.offsetPx.x(), 0.0)
                                                                 : obs.match.offsetPx;
  if (options_.mode == CorrectionMode::kFull && options_.landmarkRoll && !wide &&
      t.rotation.valid) {
    // The fit with rotation also refines the offset, which the parabola took without it.
    const RotationMatch rot =
        refineMatchWithRotation(image, g.centrePx, g.axes, t.rotation, obs.match.offsetPx);
    if (rot.converged()) {
      obs.rollObserved = true;
      obs.rollDeg = rot.angleDeg;
      obs.rollSigmaDeg = std::max(rot.angleSigmaDeg, options_.landmarkRollSigmaDeg);
      offset = rot.offsetPx;
    }
  }
  obs.observedPx = g.centrePx + g.axes * offset;
  // Steps 2-3: back-project and take to C0 with the orientation used for the prediction.
  const Vec3 observedC0 = R_pred.transpose() * camera_.backProject(obs.observedPx);
  obs.dAzimuthDeg = azimuthCorrectionDeg(t.tangent.d, observedC0);  // eq. (2)
  return true;
}

FrameResult DriftCorrector::processFrame(int64_t tNs, const cv::Mat& image,
                                         const Mat3& R_VW_sensor) {
  const auto start = std::chrono::steady_clock::now();
  FrameResult r;
  r.tNs = tNs;
  const bool wide = options_.reacquire && lost();
  r.reacquiring = wide;
  if (options_.mode == CorrectionMode::kFull) {
    // The filter's prediction step: the offsets follow the sensor's turn and wander.
    const double sensorAzimuthDeg = toEuler(R_VW_sensor).azimuthDeg;
    if (lastTNs_ && tNs > *lastTNs_)
      filter_.predict(
          static_cast<double>(tNs - *lastTNs_) * 1e-9,
          lastSensorAzimuthDeg_ ? wrapDeg(sensorAzimuthDeg - *lastSensorAzimuthDeg_) : 0.0);
    lastSensorAzimuthDeg_ = sensorAzimuthDeg;
    if (wide) filter_.resetOffsets(filter_.offsetsDeg());
    takeFilterCorrection();
    fitPriorCovarianceRad2_ = filter_.frameCovarianceRad2();
  }
  lastTNs_ = tNs;
  // The visual gyro's chain moves the prediction where the last update was weak; after a
  // good one it is left for the frames that do not update.
  constexpr int kGoodUpdate = 3;
  bool gyroTracked = false;
  if (gyro_ && wide) chainR_.reset();
  if (gyro_ && chainR_ && previousUsed_ < kGoodUpdate) {
    gyroTracked = true;
    stepVisualGyro(r, image, R_VW_sensor);
  }
  r.before = correction_;
  const Mat3 R_pred = correction_.apply(R_VW_sensor);  // step 1 of 3.4
  r.landmarks.reserve(tracked_.size());
  for (const Tracked& t : tracked_) {
    LandmarkObservation obs;
    observe(t, image, R_pred, wide, obs);
    r.visible += obs.visible;
    r.reliable += obs.reliable;
    r.landmarks.push_back(obs);
  }
  r.updated = options_.mode == CorrectionMode::kPaper ? updatePaper(r, R_VW_sensor, wide)
                                                      : updateFull(r, R_VW_sensor, wide);
  if (r.updated) {
    for (LandmarkObservation& obs : r.landmarks)
      if (obs.used) obs.state = ObservationState::kUsed;
    framesWithoutUpdate_ = 0;
  } else if (r.visible > 0) {
    ++framesWithoutUpdate_;
  }
  if (gyro_) {
    if (r.updated) {
      // The chain restarts at the landmarks' fit.
      if (!gyroTracked) gyro_->remember(image);
      chainR_ = correction_.apply(R_VW_sensor);
      chainVarianceRad2_ = lastFitCovarianceRad2_.diagonal();
    } else if (!gyroTracked && chainR_) {
      stepVisualGyro(r, image, R_VW_sensor);
    } else if (!gyroTracked) {
      gyro_->remember(image);
      chainR_ = correction_.apply(R_VW_sensor);
      chainVarianceRad2_ = filter_.frameCovarianceRad2().diagonal();
    }
  }
  previousUsed_ = r.updated ? r.used : 0;
  lastSensorR_ = R_VW_sensor;
  r.after = correction_;
  const Mat3 R_after = correction_.apply(R_VW_sensor);
  for (size_t i = 0; i < r.landmarks.size(); ++i) {
    LandmarkObservation& obs = r.landmarks[i];
    if (!obs.reliable) continue;
    const Projection p = camera_.project(R_after * tracked_[i].tangent.d);
    obs.residualPx = (p.pixel - obs.observedPx).norm();
  }
  r.costUs =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  return r;
}

void DriftCorrector::stepVisualGyro(FrameResult& r, const cv::Mat& image, const Mat3& R_sensor) {
  const std::optional<VisualRotation> step = gyro_->track(image);
  if (step) {
    chainR_ = step->R_currentPrevious * *chainR_;
    chainVarianceRad2_ += Eigen::Vector3d::Constant(std::pow(degToRad(step->sigmaDeg), 2));
  } else {
    // No rotation from the images (a fast turn, a blank view): the chain keeps its offsets
    // from the sensor over this step, the azimuth moved by the filter's gain, at the cost
    // of the sensor's noise on both readings.
    const EulerZXY was = toEuler(*chainR_), sensorWas = toEuler(lastSensorR_),
                   now = toEuler(R_sensor);
    const double turnDeg = wrapDeg(now.azimuthDeg - sensorWas.azimuthDeg);
    chainR_ = fromEuler(
        now.rollDeg + (was.rollDeg - sensorWas.rollDeg),
        now.pitchDeg + (was.pitchDeg - sensorWas.pitchDeg),
        now.azimuthDeg + wrapDeg(was.azimuthDeg - sensorWas.azimuthDeg) + filter_.gain() * turnDeg);
    chainVarianceRad2_ +=
        2.0 * Eigen::Vector3d::Constant(std::pow(degToRad(options_.sensorNoiseDeg), 2));
  }
  // Two estimates of this frame's offsets with independent errors: the chain's (the visual
  // gyro's noise since the last update) and the filter's prediction (the sensor's errors).
  const EulerZXY chain = toEuler(*chainR_), sensor = toEuler(R_sensor);
  Eigen::Vector3d towardsChain(
      chain.rollDeg - sensor.rollDeg - correction_.rollDeg,
      chain.pitchDeg - sensor.pitchDeg - correction_.pitchDeg,
      wrapDeg(chain.azimuthDeg - sensor.azimuthDeg - correction_.azimuthDeg));
  towardsChain *= degToRad(1.0);
  const Eigen::Matrix3d F = filter_.frameCovarianceRad2();
  const Eigen::Matrix3d gain = F * (F + Eigen::Matrix3d(chainVarianceRad2_.asDiagonal())).inverse();
  const Eigen::Vector3d shiftDeg = radToDeg(1.0) * (gain * towardsChain);
  correction_.rollDeg += shiftDeg(0);
  correction_.pitchDeg += shiftDeg(1);
  correction_.azimuthDeg = wrapDeg(correction_.azimuthDeg + shiftDeg(2));
  const Eigen::Matrix3d fused = F - gain * F;
  fitPriorCovarianceRad2_ = 0.5 * (fused + fused.transpose());
  r.visualRotation = step.has_value();
  r.visualInliers = step ? step->inliers : 0;
}

bool DriftCorrector::updatePaper(FrameResult& r, const Mat3& /*R_sensor*/, bool wide) {
  std::vector<size_t> idx;
  std::vector<double> d;
  for (size_t i = 0; i < r.landmarks.size(); ++i) {
    if (!r.landmarks[i].reliable) continue;
    idx.push_back(i);
    d.push_back(r.landmarks[i].dAzimuthDeg);
  }
  if (static_cast<int>(d.size()) < options_.minReliable) return false;
  const double floorDeg = wide ? options_.reacquireAgreementDeg : options_.outlierFloorDeg;
  const std::vector<bool> in = robustInliers(d, options_.outlierMadFactor, floorDeg);
  markOutliers(r, idx, d, in, options_.outlierMadFactor, floorDeg);
  double sum = 0.0;
  int used = 0;
  for (size_t k = 0; k < d.size(); ++k) {
    if (!in[k]) continue;
    r.landmarks[idx[k]].used = true;
    sum += d[k];
    ++used;
  }
  r.used = used;
  if (used < options_.minReliable) return false;
  const double step = sum / used;
  if (!wide && std::abs(step) > options_.maxStepDeg) {
    for (size_t k = 0; k < d.size(); ++k) {
      if (!in[k]) continue;
      r.landmarks[idx[k]].state = ObservationState::kRejectedJump;
      r.landmarks[idx[k]].jumpStepDeg = step;
    }
    return false;
  }
  correction_.azimuthDeg = wrapDeg(correction_.azimuthDeg + step);  // eq. (3)
  return true;
}

bool DriftCorrector::updateFull(FrameResult& r, const Mat3& R_sensor, bool wide) {
  // Reject outliers on both the azimuth and the elevation disagreement, then fit the three
  // Euler offsets to all remaining matches by Gauss-Newton.
  const Mat3 R_pred = r.before.apply(R_sensor);
  std::vector<size_t> idx;
  std::vector<double> dAz, dEl;
  std::vector<Vec3> observedCam;
  for (size_t i = 0; i < r.landmarks.size(); ++i) {
    const LandmarkObservation& obs = r.landmarks[i];
    if (!obs.reliable) continue;
    idx.push_back(i);
    dAz.push_back(obs.dAzimuthDeg);
    const Vec3 observedC0 = R_pred.transpose() * camera_.backProject(obs.observedPx);
    dEl.push_back(elevationDeg(observedC0) - elevationDeg(tracked_[i].tangent.d));
    observedCam.push_back(camera_.backProject(obs.observedPx));
  }
  if (static_cast<int>(idx.size()) < options_.minReliable) return false;
  const double floorDeg = wide ? options_.reacquireAgreementDeg : options_.outlierFloorDeg;
  const std::vector<bool> inAz = robustInliers(dAz, options_.outlierMadFactor, floorDeg);
  const std::vector<bool> inEl = robustInliers(dEl, options_.outlierMadFactor, floorDeg);
  markOutliers(r, idx, dEl, inEl, options_.outlierMadFactor, floorDeg);
  markOutliers(r, idx, dAz, inAz, options_.outlierMadFactor, floorDeg);
  std::vector<size_t> use;
  for (size_t k = 0; k < idx.size(); ++k)
    if (inAz[k] && inEl[k]) use.push_back(k);
  r.used = static_cast<int>(use.size());
  if (r.used < options_.minReliable) return false;
  for (size_t k : use) r.landmarks[idx[k]].used = true;

  const EulerZXY e = toEuler(R_sensor);
  Eigen::Vector3d x(correction_.rollDeg, correction_.pitchDeg, correction_.azimuthDeg);
  const Eigen::Vector3d x0 = x;
  auto model = [&](const Eigen::Vector3d& p) {
    return fromEuler(e.rollDeg + p(0), e.pitchDeg + p(1), e.azimuthDeg + p(2));
  };
  auto jacobian = [&](const Eigen::Vector3d& p, Mat3 dR[3]) {
    constexpr double kStepDeg = 1e-4;
    const Mat3 R = model(p);
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d pp = p;
      pp(j) += kStepDeg;
      dR[j] = (model(pp) - R) / degToRad(kStepDeg);
    }
    return R;
  };
  // The in-plane rotation (rad) the offsets p predict for a template sampled with axes: the
  // rotation of the patch axes at the orientation p against those it was sampled with (the
  // fit measures the template in the affine target, so perspective and distortion cancel),
  // and its derivatives by the offsets (per rad).
  auto rollJacobian = [&](const Eigen::Vector3d& p, const TangentFrame& tangent,
                          const Eigen::Matrix2d& sampledAxes) {
    constexpr double kStepDeg = 1e-3;
    const Eigen::Matrix2d inverse = sampledAxes.inverse();
    auto rollAt = [&](const Eigen::Vector3d& q) {
      return rotationOf(inverse * patchGeometry(camera_, tangent, model(q)).axes);
    };
    const double roll = rollAt(p);
    Eigen::RowVector3d a;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d pp = p;
      pp(j) += kStepDeg;
      a(j) = (rollAt(pp) - roll) / degToRad(kStepDeg);
    }
    return std::make_pair(roll, a);
  };
  // A match is a unit direction accurate to matchSigmaPx at the focal length.
  const double sigmaRad = options_.matchSigmaPx / patchFocalPx(camera_.intrinsics());
  const double weight = 1.0 / (sigmaRad * sigmaRad);
  const Eigen::Matrix3d prior = fitPriorCovarianceRad2_;
  // Innovation gate against the prediction: a landmark far outside what the filter's
  // uncertainty and the match accuracy allow is a mismatch, even when it is alone.
  {
    Mat3 dR[3];
    const Mat3 R0 = jacobian(x0, dR);
    const double gate = options_.innovationGateSigma;
    std::vector<size_t> kept;
    for (size_t k : use) {
      const Vec3& dC0 = tracked_[idx[k]].tangent.d;
      LandmarkObservation& obs = r.landmarks[idx[k]];
      if (obs.rollObserved) {
        // The rotation alone is gated: a landmark whose direction agrees still counts.
        const Eigen::RowVector3d a = rollJacobian(x0, tracked_[idx[k]].tangent, obs.axes).second;
        const double sigma = degToRad(obs.rollSigmaDeg);
        const double varianceRad2 = a * prior * a.transpose() + sigma * sigma;
        const double nu = degToRad(obs.rollDeg);
        obs.rollUsed = nu * nu <= gate * gate * varianceRad2;
      }
      Eigen::Matrix3d J;
      for (int j = 0; j < 3; ++j) J.col(j) = dR[j] * dC0;
      const Eigen::Matrix3d S =
          J * prior * J.transpose() + Eigen::Matrix3d::Identity() * (sigmaRad * sigmaRad);
      const Vec3 innovation = observedCam[k] - R0 * dC0;
      const double squaredSigma = innovation.dot(S.ldlt().solve(innovation));
      if (wide || squaredSigma <= gate * gate) {
        kept.push_back(k);
      } else {
        r.landmarks[idx[k]].used = r.landmarks[idx[k]].rollUsed = false;
        r.landmarks[idx[k]].state = ObservationState::kRejectedJump;
        r.landmarks[idx[k]].innovationSigma = std::sqrt(std::max(0.0, squaredSigma));
      }
    }
    use = kept;
    r.used = static_cast<int>(use.size());
    if (r.used < options_.minReliable) return false;
  }
  // Gauss-Newton on the matches with the filter's prediction as prior: offsets the
  // landmarks do not pin down (roll with landmarks close together, anything with one
  // landmark) stay where the prediction has them.
  const Eigen::Matrix3d priorInfo = prior.inverse();
  Eigen::Matrix3d JtJ;
  for (int iter = 0; iter < 4; ++iter) {
    Mat3 dR[3];
    const Mat3 R = jacobian(x, dR);
    JtJ = priorInfo;
    Eigen::Vector3d Jtr = priorInfo * (degToRad(1.0) * (x - x0));
    for (size_t k : use) {
      const Vec3& dC0 = tracked_[idx[k]].tangent.d;
      const Vec3 res = R * dC0 - observedCam[k];
      Eigen::Matrix3d J;
      for (int j = 0; j < 3; ++j) J.col(j) = dR[j] * dC0;
      JtJ += weight * J.transpose() * J;
      Jtr += weight * J.transpose() * res;
      const LandmarkObservation& obs = r.landmarks[idx[k]];
      if (!obs.rollUsed) continue;
      // The in-plane rotation the offsets predict against the one the fit measured.
      const auto [rollRad, a] = rollJacobian(x, tracked_[idx[k]].tangent, obs.axes);
      const double rollRes = rollRad - degToRad(obs.rollDeg);
      const double rollWeight = 1.0 / std::pow(degToRad(obs.rollSigmaDeg), 2);
      JtJ += rollWeight * a.transpose() * a;
      Jtr += rollWeight * a.transpose() * rollRes;
    }
    const Eigen::Vector3d deltaRad = -JtJ.ldlt().solve(Jtr);
    x += deltaRad * radToDeg(1.0);
    if (deltaRad.norm() < 1e-10) break;
  }
  const Eigen::Vector3d step = x - x0;
  if (!x.allFinite()) return false;
  if (!wide && step.cwiseAbs().maxCoeff() > options_.maxStepDeg) return false;
  // The filter takes what the matches added to the prior; the frame's correction is the
  // fit itself, which follows the sensor's noise on this reading too.
  filter_.takeFrame(x, JtJ - priorInfo, x0, prior);
  lastFitCovarianceRad2_ = JtJ.inverse();
  takeFilterCorrection();
  correction_.rollDeg = x(0);
  correction_.pitchDeg = x(1);
  correction_.azimuthDeg = wrapDeg(x(2));
  return true;
}

}  // namespace vantage
