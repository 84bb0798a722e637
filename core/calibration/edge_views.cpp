#include "core/calibration/edge_views.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/sensor/sensor_track.h"

namespace vantage {

namespace {

double nearestDeg(const std::vector<EdgeView>& views, const Mat3& R_ST, size_t skip) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < views.size(); ++i)
    if (i != skip) best = std::min(best, rotationAngleDeg(views[i].R_ST, R_ST));
  return best;
}

}  // namespace

std::string EdgeViewRules::check() const {
  if (!(stillSec > 0) || !(maxRateDegPerSec > 0))
    return "stillSec and maxRateDegPerSec must be positive";
  if (!(minSeparationDeg >= 0)) return "minSeparationDeg must not be negative";
  if (maxViews < 2) return "maxViews must be at least 2";
  if (minEdges < 0) return "minEdges must not be negative";
  return "";
}

EdgeViewCollector::EdgeViewCollector(const EdgeViewRules& rules) : rules_(rules) {
  assert(rules_.check().empty());
}

ViewOffer EdgeViewCollector::offer(int64_t tNs, const cv::Mat& smoothed,
                                   const std::vector<SensorSample>& samples, int edgesFound,
                                   double azimuthTurnedDeg) {
  const int64_t t0 = tNs - static_cast<int64_t>(rules_.stillSec * 1e9);
  if (samples.empty() || samples.front().tNs > t0) return ViewOffer::kNoSensor;
  const std::optional<Quat> q = sensorAt(samples, tNs);
  if (!q) return ViewOffer::kNoSensor;
  const Mat3 R_ST = toMatrix(*q);
  // Still: no sample over the window is farther from the frame's orientation than the
  // allowed rate over the whole window.
  const double allowedDeg = rules_.maxRateDegPerSec * rules_.stillSec;
  for (const SensorSample& s : samples) {
    if (s.tNs < t0 || s.tNs > tNs) continue;
    if (rotationAngleDeg(toMatrix(s.R_ST), R_ST) > allowedDeg) return ViewOffer::kMoving;
  }
  if (edgesFound < rules_.minEdges) return ViewOffer::kFewEdges;
  const double nearest = nearestDeg(views_, R_ST, views_.size());
  if (nearest < rules_.minSeparationDeg) return ViewOffer::kSeen;
  EdgeView view{tNs, smoothed, R_ST, azimuthTurnedDeg};
  if (static_cast<int>(views_.size()) < rules_.maxViews) {
    views_.push_back(std::move(view));
    return ViewOffer::kKept;
  }
  // Full: the view most crowded by another gives way when the new one is less crowded.
  size_t crowded = 0;
  double crowdedDeg = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < views_.size(); ++i) {
    const double d = nearestDeg(views_, views_[i].R_ST, i);
    if (d < crowdedDeg) crowdedDeg = d, crowded = i;
  }
  if (nearest <= crowdedDeg) return ViewOffer::kSeen;
  views_[crowded] = std::move(view);
  return ViewOffer::kReplaced;
}

EdgeViewSpread EdgeViewCollector::spread(const SensorCalibration& calibration) const {
  EdgeViewSpread s;
  s.views = static_cast<int>(views_.size());
  if (views_.empty()) return s;
  double pitchLo = 1e9, pitchHi = -1e9, rollLo = 1e9, rollHi = -1e9;
  for (const EdgeView& v : views_) {
    const Mat3 R_VW = calibration.viewFromSensor(v.R_ST);
    const EulerZXY e = toEuler(R_VW);
    pitchLo = std::min(pitchLo, e.pitchDeg), pitchHi = std::max(pitchHi, e.pitchDeg);
    rollLo = std::min(rollLo, e.rollDeg), rollHi = std::max(rollHi, e.rollDeg);
    // The angle between the camera's up and the world's up.
    const double c = std::clamp(R_VW(1, 1), -1.0, 1.0);
    s.largestTiltDeg = std::max(s.largestTiltDeg, radToDeg(std::acos(c)));
  }
  s.pitchSpreadDeg = pitchHi - pitchLo;
  s.rollSpreadDeg = rollHi - rollLo;
  return s;
}

std::string edgeViewAdvice(const EdgeViewSpread& spread, int minViews) {
  char text[240];
  if (spread.views < minViews) {
    std::snprintf(text, sizeof text,
                  "%d more view(s) needed (%d of %d): pause the head at other orientations "
                  "where the wireframe has lines",
                  minViews - spread.views, spread.views, minViews);
    return text;
  }
  if (spread.largestTiltDeg < 8.0) {
    std::snprintf(text, sizeof text,
                  "the views lean at most %.1f deg from level: theta_SV shows only when the head "
                  "is not level; look up and down and tilt the head (8 deg or more helps)",
                  spread.largestTiltDeg);
    return text;
  }
  return "";
}

}  // namespace vantage
