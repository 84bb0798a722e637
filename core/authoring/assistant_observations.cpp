#include "core/authoring/assistant_observations.h"

#include <algorithm>
#include <cstddef>
#include <cstdio>

#include "core/util/clock.h"

namespace vantage {

AssistantObservations::AssistantObservations(SiteDocument& document, const SourceFeed& feed,
                                             const SiteWireframes& wireframes,
                                             const CalibrationWorkflow& calibration)
    : document_(document), feed_(feed), wireframes_(wireframes), calibration_(calibration) {}

void AssistantObservations::click(const Vec2& pixel, bool landmarkPoint) {
  if (landmarkPoint) {
    clearPickedVertex();  // a landmark, not a vertex
  } else if (!pickedVertex_ && pickVertex(pixel)) {
    return;
  }
  addObservation(pixel);  // without a sensor sample the click records nothing
}

bool AssistantObservations::pickVertex(const Vec2& pixel, double radiusPx) {
  const Mat3 R_VW = calibration_.overlayR_VW();
  double best = radiusPx;
  std::optional<int> found;
  for (const WireframeVertex& v : wireframes_.vertices()) {
    const std::optional<Vec2> p = wireframes_.vertexPixel(v.pointId, R_VW);
    if (!p) continue;
    const double d = (*p - pixel).norm();
    if (d < best) {
      best = d;
      found = v.pointId;
    }
  }
  pickedVertex_ = found;
  return found.has_value();
}

std::optional<Vec2> AssistantObservations::pickedVertexPixel() const {
  if (!pickedVertex_) return std::nullopt;
  return wireframes_.vertexPixel(*pickedVertex_, calibration_.overlayR_VW());
}

Status AssistantObservations::addObservation(const Vec2& pixel) {
  const std::optional<Mat3> R_ST = feed_.sensorAtFrame();
  if (!R_ST) return Failure{"no sensor sample at the shown frame"};
  CalibrationObservation o;
  o.R_ST = *R_ST;
  o.pixel = pixel;
  if (pickedVertex_) {
    const WireframeVertex& v = wireframes_.vertices()[static_cast<size_t>(*pickedVertex_)];
    o.pointId = v.pointId;
    o.directionW = (v.pointW - document_.site().viewpointW).normalized();
    pickedVertex_.reset();
  } else {
    o.pointId = landmarkPointId_;
  }
  observations_.push_back(o);
  return Done{};
}

size_t AssistantObservations::forgetModelGeometry() {
  pickedVertex_.reset();
  const size_t before = observations_.size();
  observations_.erase(
      std::remove_if(observations_.begin(), observations_.end(),
                     [](const CalibrationObservation& o) { return o.directionW.has_value(); }),
      observations_.end());
  const size_t gone = before - observations_.size();
  if (gone > 0) lastFit_.reset();
  return gone;
}

void AssistantObservations::removeLastObservation() {
  if (!observations_.empty()) observations_.pop_back();
}

void AssistantObservations::removeObservation(size_t index) {
  if (index >= observations_.size()) return;
  observations_.erase(observations_.begin() + static_cast<std::ptrdiff_t>(index));
  lastFit_.reset();
}

AssistantReadiness AssistantObservations::readiness() const {
  AssistantReadiness r;
  r.observations = static_cast<int>(observations_.size());
  const SensorCalibration& calibration = document_.site().calibration;
  std::vector<Mat3> views;
  double pitchLo = 1e9, pitchHi = -1e9, rollLo = 1e9, rollHi = -1e9;
  for (const CalibrationObservation& o : observations_) {
    const bool seen = std::any_of(views.begin(), views.end(), [&](const Mat3& v) {
      return rotationAngleDeg(v, o.R_ST) <= 1.0;
    });
    if (seen) continue;
    views.push_back(o.R_ST);
    const EulerZXY e = toEuler(calibration.viewFromSensor(o.R_ST));
    pitchLo = std::min(pitchLo, e.pitchDeg), pitchHi = std::max(pitchHi, e.pitchDeg);
    rollLo = std::min(rollLo, e.rollDeg), rollHi = std::max(rollHi, e.rollDeg);
  }
  r.views = static_cast<int>(views.size());
  if (r.views > 0) {
    r.pitchSpreadDeg = pitchHi - pitchLo;
    r.rollSpreadDeg = rollHi - rollLo;
  }
  char text[240];
  if (r.observations < r.needed) {
    std::snprintf(text, sizeof text,
                  "%d more observation(s) needed (%d of %d): pause the head, click a vertex, "
                  "then where it is; several points per view are fine",
                  r.needed - r.observations, r.observations, r.needed);
    r.advice = text;
  } else if (r.pitchSpreadDeg < kHelpfulPitchSpreadDeg) {
    std::snprintf(text, sizeof text,
                  "the views span %.1f deg of pitch: add views looking up or down (%.0f deg or "
                  "more helps theta_SV)",
                  r.pitchSpreadDeg, kHelpfulPitchSpreadDeg);
    r.advice = text;
  }
  return r;
}

std::optional<Vec2> AssistantObservations::observationPixelNow(size_t index) const {
  if (index >= observations_.size()) return std::nullopt;
  const CalibrationObservation& o = observations_[index];
  const Site& site = document_.site();
  const PinholeCamera camera(site.camera);
  const Vec3 rayW =
      site.calibration.viewFromSensor(o.R_ST).transpose() * camera.backProject(o.pixel);
  const Projection p = camera.project(calibration_.overlayR_VW() * rayW);
  if (p.status == ProjectionStatus::kBehindCamera) return std::nullopt;
  return p.pixel;
}

void AssistantObservations::clearObservations() {
  observations_.clear();
  lastFit_.reset();
}

Status AssistantObservations::fit(CalibrationRefinement refinement) {
  const Site& site = document_.site();
  lastFit_ = fitCalibration(site.camera, site.calibration, observations_, refinement);
  if (!lastFit_->ok) return Failure{lastFit_->why.empty() ? "no fit" : lastFit_->why};
  return Done{};
}

Status AssistantObservations::applyFit() {
  if (!lastFit_ || !lastFit_->ok) return Failure{"no fit to apply"};
  CalibrationInfo info = document_.site().calibrationInfo;
  info.calibrated = true;
  info.createdUtc = utcNow();
  char method[200];
  std::snprintf(method, sizeof method,
                "calibration assistant: %d observations of %d points, rms %.2f -> %.2f px",
                lastFit_->observations, lastFit_->points, lastFit_->rmsBeforePx,
                lastFit_->rmsAfterPx);
  info.method = method;
  document_.execute(commands::setCalibration(lastFit_->calibration, info));
  return Done{};
}

}  // namespace vantage
