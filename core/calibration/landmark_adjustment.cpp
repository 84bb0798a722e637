#include "core/calibration/landmark_adjustment.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <unordered_map>

#include "core/runtime/drift_corrector.h"
#include "core/sensor/sensor_track.h"

namespace vantage {
namespace {

// One frame whose matches are used: the sensor's output, the correction (deg) being solved
// for, and its matches.
struct AdjustedFrame {
  int64_t tNs = 0;
  Mat3 R_ST = Mat3::Identity();
  Eigen::Vector3d correctionDeg = Eigen::Vector3d::Zero();  // roll, pitch, azimuth offsets
  struct Match {
    int landmark;  // index into the adjustment's landmarks; -1 - k: the site's k-th (held)
    Vec3 ray;      // the matched pixel's unit direction in the camera
    bool kept = true;
  };
  std::vector<Match> matches;
};

// Rotation of a frame at correction c (deg) with theta_SV at thetaSVDeg, as the runtime's
// full mode applies a correction to the sensor's Euler angles.
Mat3 rotationAt(SensorCalibration calibration, double thetaSVDeg, const Mat3& R_ST,
                const Eigen::Vector3d& cDeg) {
  calibration.setThetaSV(thetaSVDeg);
  const EulerZXY e = toEuler(calibration.viewFromSensor(R_ST));
  return fromEuler(e.rollDeg + cDeg(0), e.pitchDeg + cDeg(1), e.azimuthDeg + cDeg(2));
}

// The same with its derivatives (per rad) by c (dR[0..2]) and by theta_SV (dR[3]).
Mat3 rotationAt(const SensorCalibration& calibration, double thetaSVDeg, const Mat3& R_ST,
                const Eigen::Vector3d& cDeg, Mat3 dR[4]) {
  constexpr double kStepDeg = 1e-4;
  const Mat3 R = rotationAt(calibration, thetaSVDeg, R_ST, cDeg);
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d c = cDeg;
    c(j) += kStepDeg;
    dR[j] = (rotationAt(calibration, thetaSVDeg, R_ST, c) - R) / degToRad(kStepDeg);
  }
  dR[3] = (rotationAt(calibration, thetaSVDeg + kStepDeg, R_ST, cDeg) - R) / degToRad(kStepDeg);
  return R;
}

}  // namespace

std::vector<Landmark> adjustLandmarks(const Site& site, const Recording& recording,
                                      const std::vector<Landmark>& landmarks,
                                      const std::vector<Landmark>& helpers, int64_t fromFrame,
                                      const LandmarkAdjustmentOptions& options,
                                      LandmarkAdjustmentReport* report) {
  LandmarkAdjustmentReport rep;
  rep.shiftDeg.assign(landmarks.size(), 0.0);
  auto refuse = [&](const std::string& why) {
    rep.ok = false;
    rep.why = why;
    if (report) *report = rep;
    return landmarks;
  };
  if (landmarks.empty()) return refuse("no landmark to adjust");
  if (recording.sensor().empty()) return refuse("the recording has no sensor samples");
  if (fromFrame < 0 || fromFrame >= recording.frameCount())
    return refuse("the calibration frame " + std::to_string(fromFrame) +
                  " is not in the recording (" + std::to_string(recording.frameCount()) +
                  " frames)");
  if (options.frameStep < 1 || options.searchHalfPx < 1 || options.iterations < 1 ||
      !(options.huberPx > 0) || !(options.rejectPx > options.huberPx) ||
      !(options.anchorSigmaDeg > 0) || !(options.landmarkPriorSigmaDeg > 0) ||
      (options.estimateThetaSV &&
       (!(options.thetaSVPriorSigmaDeg > 0) || !(options.thetaSVMaxSigmaDeg > 0))))
    return refuse("invalid adjustment options");
  if (options.estimateThetaSV && !site.landmarks.empty())
    return refuse("theta_SV cannot be adjusted: the site's " +
                  std::to_string(site.landmarks.size()) +
                  " landmarks were captured at its current theta_SV");

  // The landmarks solved for: the given ones, then the helpers; the site's are held.
  std::vector<Landmark> all = landmarks;
  all.insert(all.end(), helpers.begin(), helpers.end());
  std::unordered_map<int, int> indexOfId;
  for (size_t i = 0; i < all.size(); ++i) {
    if (!indexOfId.emplace(all[i].id, static_cast<int>(i)).second)
      return refuse("two landmarks have the id " + std::to_string(all[i].id));
    if (!TangentFrame::of(all[i].directionC0))
      return refuse("landmark " + std::to_string(all[i].id) + " is too close to the zenith");
  }
  const int free = static_cast<int>(all.size());
  std::vector<Landmark> tracked = site.landmarks;
  // A held landmark's matches pin their frame as a free one's do: index -1 - k for the
  // site's k-th landmark.
  for (size_t k = 0; k < site.landmarks.size(); ++k) {
    const int id = site.landmarks[k].id;
    if (indexOfId.count(id))
      return refuse("landmark " + std::to_string(id) + " is in the site already");
    indexOfId.emplace(id, -1 - static_cast<int>(k));
  }
  tracked.insert(tracked.end(), all.begin(), all.end());

  CompensatorOptions compensator = site.matcher.compensator;
  compensator.mode = CorrectionMode::kFull;
  compensator.landmarkRoll = false;
  compensator.visualGyro = false;  // only the matches and a start for each frame are kept
  compensator.searchHalfWidthPx = std::max(compensator.searchHalfWidthPx, options.searchHalfPx);
  compensator.searchHalfHeightPx = std::max(compensator.searchHalfHeightPx, options.searchHalfPx);
  compensator.reacquireHalfRangePx =
      std::max(compensator.reacquireHalfRangePx, 2 * options.searchHalfPx + 1);
  DriftCorrector corrector(site.camera, tracked, compensator);
  const PinholeCamera camera(site.camera);

  // 1. Where each landmark matched, every frameStep-th frame.
  std::vector<AdjustedFrame> frames;
  FrameReader reader(recording);
  const int64_t lastFrame = recording.frameCount() - 1;
  for (int64_t f = fromFrame; f <= lastFrame; ++f) {
    const int64_t tNs = recording.frameTimesNs()[static_cast<size_t>(f)];
    const auto sample = sensorAt(recording.sensor(), tNs + site.calibration.sensorLatencyNs());
    if (!sample) continue;
    const Mat3 R_sensor = site.calibration.viewFromSensor(toMatrix(*sample));
    const FrameResult result = corrector.processFrame(tNs, reader.read(f), R_sensor);
    if (options.progress) options.progress(f, lastFrame);
    if ((f - fromFrame) % options.frameStep != 0) continue;
    AdjustedFrame frame;
    frame.tNs = tNs;
    frame.R_ST = toMatrix(*sample);
    const DriftCorrection& c = corrector.correction();
    frame.correctionDeg = Eigen::Vector3d(c.rollDeg, c.pitchDeg, c.azimuthDeg);
    for (const LandmarkObservation& o : result.landmarks) {
      if (!o.reliable) continue;
      const auto at = indexOfId.find(o.id);
      if (at == indexOfId.end()) continue;
      frame.matches.push_back({at->second, camera.backProject(o.observedPx)});
    }
    frames.push_back(std::move(frame));
  }
  if (frames.size() < 2) return refuse("fewer than two frames with a sensor sample");
  const bool anchored = frames.front().tNs == recording.frameTimesNs()[fromFrame];

  // 2. Gauss-Newton on [correction per frame (3, rad), tangent offset per landmark (2, rad)].
  const int nFrames = static_cast<int>(frames.size());
  const int thetaCol = 3 * nFrames + 2 * free;  // theta_SV's unknown, when estimated
  const double thetaSV0Deg = site.calibration.thetaSVDeg;
  double thetaSVDeg = thetaSV0Deg;
  const double focalPx = patchFocalPx(site.camera);
  const double sigmaRad = compensator.matchSigmaPx / focalPx;
  const double tiltWalk = degToRad(compensator.tiltWalkDegPerSqrtSec);
  const double azWalk = degToRad(compensator.azimuthWalkDegPerSqrtSec);
  std::vector<Vec3> direction(all.size());
  for (size_t i = 0; i < all.size(); ++i) direction[i] = all[i].directionC0.normalized();
  std::vector<Vec3> heldDirection;
  for (const Landmark& lm : site.landmarks) heldDirection.push_back(lm.directionC0.normalized());
  auto directionOf = [&](int index) -> const Vec3& {
    return index >= 0 ? direction[static_cast<size_t>(index)]
                      : heldDirection[static_cast<size_t>(-1 - index)];
  };

  auto rms = [&]() {
    double sum = 0.0;
    int n = 0;
    for (const AdjustedFrame& fr : frames) {
      const Mat3 R = rotationAt(site.calibration, thetaSVDeg, fr.R_ST, fr.correctionDeg);
      for (const auto& m : fr.matches) {
        if (!m.kept) continue;
        sum += (R * directionOf(m.landmark) - m.ray).squaredNorm();
        ++n;
      }
    }
    return n ? std::sqrt(sum / n) * focalPx : 0.0;
  };
  rep.rmsBeforePx = rms();

  // The solve, from the registered state: with theta_SV, or with it held.
  const std::vector<Vec3> registeredDirection = direction;
  std::vector<Eigen::Vector3d> filterCorrection;
  for (const AdjustedFrame& fr : frames) filterCorrection.push_back(fr.correctionDeg);
  auto solve = [&](bool withTheta) -> std::optional<std::string> {
    direction = registeredDirection;
    thetaSVDeg = thetaSV0Deg;
    for (size_t k = 0; k < frames.size(); ++k) {
      frames[k].correctionDeg = filterCorrection[k];
      for (auto& m : frames[k].matches) m.kept = true;
    }
    const int nUnknowns = thetaCol + (withTheta ? 1 : 0);
    for (int iter = 0; iter < options.iterations; ++iter) {
      if (iter == 1) {  // once the first solve has moved the landmarks: drop the mismatches
        for (AdjustedFrame& fr : frames) {
          const Mat3 R = rotationAt(site.calibration, thetaSVDeg, fr.R_ST, fr.correctionDeg);
          for (auto& m : fr.matches)
            m.kept = (R * directionOf(m.landmark) - m.ray).norm() * focalPx <= options.rejectPx;
        }
      }
      std::vector<Eigen::Triplet<double>> triplets;
      Eigen::VectorXd g = Eigen::VectorXd::Zero(nUnknowns);
      auto addBlock = [&](int row, int col, const Eigen::MatrixXd& block) {
        for (int r = 0; r < block.rows(); ++r)
          for (int c = 0; c < block.cols(); ++c)
            triplets.emplace_back(row + r, col + c, block(r, c));
      };
      // The calibration frame: correction zero there.
      if (anchored) {
        const double w = 1.0 / std::pow(degToRad(options.anchorSigmaDeg), 2);
        addBlock(0, 0, Eigen::Matrix3d::Identity() * w);
        g.segment<3>(0) += w * degToRad(1.0) * frames.front().correctionDeg;
      }
      // Between frames: the runtime's random walk.
      for (int k = 0; k + 1 < nFrames; ++k) {
        const double dtSec = std::max(1e-3, (frames[k + 1].tNs - frames[k].tNs) * 1e-9);
        const Eigen::Vector3d w =
            Eigen::Vector3d(tiltWalk * tiltWalk, tiltWalk * tiltWalk, azWalk * azWalk)
                .cwiseInverse() /
            dtSec;
        const Eigen::Vector3d d =
            degToRad(1.0) * (frames[k + 1].correctionDeg - frames[k].correctionDeg);
        const Eigen::Matrix3d W = w.asDiagonal();
        addBlock(3 * k, 3 * k, W);
        addBlock(3 * (k + 1), 3 * (k + 1), W);
        addBlock(3 * k, 3 * (k + 1), -W);
        addBlock(3 * (k + 1), 3 * k, -W);
        g.segment<3>(3 * k) -= W * d;
        g.segment<3>(3 * (k + 1)) += W * d;
      }
      // Each landmark near where it was captured (only matters for one seen in few frames).
      std::vector<TangentFrame> tangent(all.size());
      const double wPrior = 1.0 / std::pow(degToRad(options.landmarkPriorSigmaDeg), 2);
      for (int i = 0; i < free; ++i) {
        tangent[static_cast<size_t>(i)] = *TangentFrame::of(direction[static_cast<size_t>(i)]);
        const int col = 3 * nFrames + 2 * i;
        addBlock(col, col, Eigen::Matrix2d::Identity() * wPrior);
        const Vec3 off =
            direction[static_cast<size_t>(i)] - all[static_cast<size_t>(i)].directionC0;
        g(col) += wPrior * off.dot(tangent[static_cast<size_t>(i)].right);
        g(col + 1) += wPrior * off.dot(tangent[static_cast<size_t>(i)].down);
      }
      // theta_SV near the site's (it is seen only where the head pitches).
      if (withTheta) {
        const double w = 1.0 / std::pow(degToRad(options.thetaSVPriorSigmaDeg), 2);
        triplets.emplace_back(thetaCol, thetaCol, w);
        g(thetaCol) += w * degToRad(thetaSVDeg - thetaSV0Deg);
      }
      // The matches.
      for (int k = 0; k < nFrames; ++k) {
        Mat3 dR[4];
        const Mat3 R =
            rotationAt(site.calibration, thetaSVDeg, frames[k].R_ST, frames[k].correctionDeg, dR);
        for (const auto& m : frames[k].matches) {
          if (!m.kept) continue;
          const Vec3& d = directionOf(m.landmark);
          const Vec3 res = R * d - m.ray;
          const double px = res.norm() * focalPx;
          const double w =
              (px <= options.huberPx ? 1.0 : options.huberPx / px) / (sigmaRad * sigmaRad);
          Eigen::Matrix3d Jf;
          for (int j = 0; j < 3; ++j) Jf.col(j) = dR[j] * d;
          addBlock(3 * k, 3 * k, w * Jf.transpose() * Jf);
          g.segment<3>(3 * k) += w * Jf.transpose() * res;
          if (withTheta) {
            const Vec3 Jt = dR[3] * d;
            triplets.emplace_back(thetaCol, thetaCol, w * Jt.dot(Jt));
            const Eigen::Vector3d Jft = w * Jf.transpose() * Jt;
            for (int j = 0; j < 3; ++j) {
              triplets.emplace_back(3 * k + j, thetaCol, Jft(j));
              triplets.emplace_back(thetaCol, 3 * k + j, Jft(j));
            }
            g(thetaCol) += w * Jt.dot(res);
            if (m.landmark >= 0) {
              const TangentFrame& t = tangent[static_cast<size_t>(m.landmark)];
              const int col = 3 * nFrames + 2 * m.landmark;
              const double a = w * (R * t.right).dot(Jt), b = w * (R * t.down).dot(Jt);
              triplets.emplace_back(col, thetaCol, a);
              triplets.emplace_back(thetaCol, col, a);
              triplets.emplace_back(col + 1, thetaCol, b);
              triplets.emplace_back(thetaCol, col + 1, b);
            }
          }
          if (m.landmark < 0) continue;
          const TangentFrame& t = tangent[static_cast<size_t>(m.landmark)];
          Eigen::Matrix<double, 3, 2> Jl;
          Jl.col(0) = R * t.right;
          Jl.col(1) = R * t.down;
          const int col = 3 * nFrames + 2 * m.landmark;
          addBlock(col, col, w * Jl.transpose() * Jl);
          addBlock(3 * k, col, w * Jf.transpose() * Jl);
          addBlock(col, 3 * k, w * Jl.transpose() * Jf);
          g.segment<2>(col) += w * Jl.transpose() * res;
        }
      }
      Eigen::SparseMatrix<double> H(nUnknowns, nUnknowns);
      H.setFromTriplets(triplets.begin(), triplets.end());
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
      if (solver.info() != Eigen::Success)
        return std::string("the adjustment's equations are singular");
      const Eigen::VectorXd step = -solver.solve(g);
      if (!step.allFinite()) return std::string("the adjustment did not converge (not finite)");
      for (int k = 0; k < nFrames; ++k)
        frames[k].correctionDeg += radToDeg(1.0) * step.segment<3>(3 * k);
      if (withTheta) {
        thetaSVDeg += radToDeg(step(thetaCol));
        if (iter + 1 == options.iterations || step.cwiseAbs().maxCoeff() < 1e-9) {
          Eigen::VectorXd unit = Eigen::VectorXd::Zero(nUnknowns);
          unit(thetaCol) = 1.0;  // its marginal variance: the last entry of H^-1
          rep.thetaSVSigmaDeg = radToDeg(std::sqrt(std::max(0.0, solver.solve(unit)(thetaCol))));
        }
      }
      for (int i = 0; i < free; ++i) {
        const TangentFrame& t = tangent[static_cast<size_t>(i)];
        const int col = 3 * nFrames + 2 * i;
        direction[static_cast<size_t>(i)] =
            (t.d + step(col) * t.right + step(col + 1) * t.down).normalized();
        if (!TangentFrame::of(direction[static_cast<size_t>(i)]))
          return std::string("landmark " + std::to_string(all[static_cast<size_t>(i)].id) +
                             " moved to the zenith");
      }
      if (step.cwiseAbs().maxCoeff() < 1e-9) break;
    }
    return std::nullopt;
  };
  bool withTheta = options.estimateThetaSV;
  if (const auto failed = solve(withTheta)) return refuse(*failed);
  if (withTheta && rep.thetaSVSigmaDeg > options.thetaSVMaxSigmaDeg) {
    char note[160];
    std::snprintf(note, sizeof note,
                  "theta_SV kept: the recording shows it only to +-%.2f deg (more than %.2f)",
                  rep.thetaSVSigmaDeg, options.thetaSVMaxSigmaDeg);
    rep.thetaSVNote = note;
    withTheta = false;
    if (const auto failed = solve(false)) return refuse(*failed);
  }
  rep.rmsAfterPx = rms();
  for (const AdjustedFrame& fr : frames) {
    ++rep.frames;
    for (const auto& m : fr.matches) (m.kept ? rep.observations : rep.rejected) += 1;
  }

  std::vector<Landmark> out = landmarks;
  for (size_t i = 0; i < out.size(); ++i) {
    const double shift = radToDeg(
        std::acos(std::clamp(direction[i].dot(out[i].directionC0.normalized()), -1.0, 1.0)));
    rep.shiftDeg[i] = shift;
    if (shift > options.maxShiftDeg) {
      return refuse("landmark " + std::to_string(out[i].id) + " would move " +
                    std::to_string(shift) + " deg (more than " +
                    std::to_string(options.maxShiftDeg) + "): its matches disagree");
    }
    out[i].directionC0 = direction[i];
    // The orientation it was captured at, as the adjustment has it now: the sensor then,
    // with the correction of the nearest frame used.
    const auto near =
        std::min_element(frames.begin(), frames.end(), [&](const auto& a, const auto& b) {
          return std::abs(a.tNs - out[i].captureTNs) < std::abs(b.tNs - out[i].captureTNs);
        });
    const auto sample =
        sensorAt(recording.sensor(), out[i].captureTNs + site.calibration.sensorLatencyNs());
    if (sample && std::abs(near->tNs - out[i].captureTNs) <= 100'000'000) {
      out[i].captureR_VW =
          rotationAt(site.calibration, thetaSVDeg, toMatrix(*sample), near->correctionDeg);
      out[i].captureRollDeg = toEuler(out[i].captureR_VW).rollDeg;
    }
  }
  if (withTheta) {
    rep.thetaSVEstimated = true;
    rep.thetaSVDeg = wrapDeg(thetaSVDeg);
  }
  rep.ok = true;
  if (report) *report = rep;
  return out;
}

}  // namespace vantage
