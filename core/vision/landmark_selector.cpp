#include "core/vision/landmark_selector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace vantage {

std::string LandmarkSelectorOptions::check() const {
  std::ostringstream err;
  if (count < 1)
    err << "count must be at least 1, got " << count;
  else if (candidatesPerFrame < 1)
    err << "candidatesPerFrame must be at least 1, got " << candidatesPerFrame;
  else if (capture.templateSizePx < 8)
    err << "template size must be at least 8 px, got " << capture.templateSizePx;
  else if (!(minSeparationDeg >= 0))
    err << "minSeparationDeg must not be negative, got " << minSeparationDeg;
  return err.str();
}

std::vector<LandmarkCandidate> findLandmarkCandidates(const cv::Mat& frame,
                                                      const PinholeCamera& camera, const Mat3& R_VW,
                                                      int64_t frameIndex,
                                                      const LandmarkSelectorOptions& options) {
  const CaptureOptions& cap = options.capture;
  // Keep the template and twice the search window (as captureLandmark judges uniqueness)
  // inside the image, with a margin for later predictions; and the whole re-acquisition
  // range, so that its uniqueness is judged over all of it (a window grid's next window is
  // 20-50 px away).
  const int marginX = cap.templateSizePx / 2 +
                      std::max(2 * cap.searchHalfWidthPx, cap.reacquireHalfRangePx) +
                      int(options.borderPx);
  const int marginY = cap.templateSizePx / 2 +
                      std::max(2 * cap.searchHalfHeightPx, cap.reacquireHalfRangePx) +
                      int(options.borderPx);
  const cv::Rect inner(marginX, marginY, frame.cols - 2 * marginX, frame.rows - 2 * marginY);
  std::vector<LandmarkCandidate> out;
  if (inner.width <= 0 || inner.height <= 0) return out;

  cv::Mat strength;
  cv::cornerMinEigenVal(frame, strength, 5, 3);
  cv::Mat mask = cv::Mat::zeros(frame.size(), CV_8UC1);
  mask(inner).setTo(255);
  std::vector<cv::Point2f> corners;
  // Corners at least half a template apart: neighbours would share most of their patch.
  cv::goodFeaturesToTrack(frame, corners, options.candidatesPerFrame, 0.01,
                          cap.templateSizePx / 2.0, mask, 5);
  for (const cv::Point2f& c : corners) {
    const Vec2 px(c.x, c.y);
    const Vec3 d = landmarkDirection(camera, px, R_VW);
    if (std::abs(directionElevationDeg(d)) > options.maxElevationDeg) continue;
    auto lm = captureLandmark(frame, camera, R_VW, d, cap);
    if (!lm || lm->quality.weakTexture || lm->quality.weakUniqueness) continue;
    LandmarkCandidate cand;
    cand.cornerStrength = strength.at<float>(cvRound(c.y), cvRound(c.x));
    cand.score = cand.cornerStrength * lm->quality.uniqueness;
    cand.landmark = std::move(*lm);
    cand.pixel = px;
    cand.frameIndex = frameIndex;
    out.push_back(std::move(cand));
  }
  return out;
}

namespace {

double angleBetweenDeg(const Vec3& a, const Vec3& b) {
  return radToDeg(std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
}

// How much a candidate is worth on its own: corner strengths span orders of magnitude, so
// their logarithm is compared, less a little for elevations the head's pitching takes out
// of view more often.
double ownValue(const LandmarkCandidate& c) {
  const double elevation = directionElevationDeg(c.landmark.directionC0) / 6.0;
  return std::log(std::max(c.score, 1e-12)) - elevation * elevation;
}

}  // namespace

std::vector<LandmarkCandidate> chooseLandmarks(std::vector<LandmarkCandidate> candidates,
                                               const LandmarkSelectorOptions& options,
                                               const std::vector<Landmark>& existing) {
  std::vector<Vec3> taken;
  for (const Landmark& lm : existing) taken.push_back(lm.directionC0.normalized());
  auto farFromTaken = [&](const Vec3& d) {
    for (const Vec3& t : taken)
      if (angleBetweenDeg(d, t) < options.minSeparationDeg) return false;
    return true;
  };
  std::vector<LandmarkCandidate> chosen;
  auto take = [&](size_t i) {
    taken.push_back(candidates[i].landmark.directionC0.normalized());
    chosen.push_back(std::move(candidates[i]));
    candidates.erase(candidates.begin() + static_cast<long>(i));
  };
  // Coverage first: the horizon cut into equal sectors, one per landmark in all, and the
  // best candidate of every sector that has none yet, so that some landmark is in view
  // wherever the operator looks.
  const int sectors = options.count + static_cast<int>(existing.size());
  const double sectorDeg = 360.0 / sectors;
  auto sectorOf = [&](const Vec3& d) {
    const double a = directionAzimuthDeg(d) + 180.0;  // [0, 360]
    return std::min(sectors - 1, static_cast<int>(a / sectorDeg));
  };
  std::vector<bool> covered(static_cast<size_t>(sectors), false);
  for (const Vec3& t : taken) covered[static_cast<size_t>(sectorOf(t))] = true;
  for (int s = 0; s < sectors && static_cast<int>(chosen.size()) < options.count; ++s) {
    if (covered[static_cast<size_t>(s)]) continue;
    size_t best = candidates.size();
    for (size_t i = 0; i < candidates.size(); ++i) {
      const Vec3 d = candidates[i].landmark.directionC0.normalized();
      if (sectorOf(d) != s || !farFromTaken(d)) continue;
      if (best == candidates.size() || ownValue(candidates[i]) > ownValue(candidates[best]))
        best = i;
    }
    if (best == candidates.size()) continue;
    covered[static_cast<size_t>(s)] = true;
    take(best);
  }
  // Then, for sectors with nothing to offer, the best of the rest, favouring azimuths far
  // from the landmarks already chosen.
  while (static_cast<int>(chosen.size()) < options.count && !candidates.empty()) {
    size_t best = candidates.size();
    double bestValue = 0.0;
    for (size_t i = 0; i < candidates.size(); ++i) {
      const Vec3 d = candidates[i].landmark.directionC0.normalized();
      if (!farFromTaken(d)) continue;
      double nearestAzDeg = 180.0;
      for (const Vec3& t : taken)
        nearestAzDeg = std::min(
            nearestAzDeg, std::abs(angleDiffDeg(directionAzimuthDeg(d), directionAzimuthDeg(t))));
      const double value =
          ownValue(candidates[i]) + std::log(0.05 + std::min(1.0, nearestAzDeg / sectorDeg));
      if (best == candidates.size() || value > bestValue) {
        bestValue = value;
        best = i;
      }
    }
    if (best == candidates.size()) break;
    take(best);
  }
  return chosen;
}

}  // namespace vantage
