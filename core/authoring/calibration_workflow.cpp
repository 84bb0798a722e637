#include "core/authoring/calibration_workflow.h"

#include <cstdio>

#include "core/math/direction.h"
#include "core/util/clock.h"
#include "core/util/message_text.h"

namespace vantage {

CalibrationWorkflow::CalibrationWorkflow(SiteDocument& document, const SourceFeed& feed,
                                         const SiteWireframes& wireframes, double captureWindowSec,
                                         double thetaVW0Deg)
    : document_(document),
      feed_(feed),
      wireframes_(wireframes),
      captureWindowSec_(captureWindowSec),
      thetaVW0Deg_(thetaVW0Deg) {}

WorkflowStage CalibrationWorkflow::stage() const {
  if (!document_.site().calibrationInfo.calibrated || realigning_) return WorkflowStage::kAligning;
  return WorkflowStage::kTuning;
}

void CalibrationWorkflow::setThetaVW0Deg(double deg) { thetaVW0Deg_ = wrapDeg(deg); }

void CalibrationWorkflow::centreCueAt(const Vec2& pixel) {
  const PinholeCamera camera(document_.site().camera);
  const Vec3 dW = Ry(thetaVW0Deg_).transpose() * camera.backProject(pixel);
  // A camera at Ry(a) looks along (-sin a, 0, -cos a).
  setThetaVW0Deg(directionAzimuthDeg(dW));
}

void CalibrationWorkflow::takeThetaVW0FromSite() {
  const Site& site = document_.site();
  if (site.calibrationInfo.calibrated) thetaVW0Deg_ = site.calibration.thetaVW0Deg;
}

Result<Capture> CalibrationWorkflow::capture() {
  lastCapture_ = [&]() -> Result<Capture> {
    if (!feed_.hasFrame()) return Failure{"no frame yet"};
    const int64_t t1 = feed_.frameTNs();
    const int64_t t0 = t1 - static_cast<int64_t>(captureWindowSec_ * 1e9);
    Capture c;
    c.average = averageSensor(feed_.sensorHistory(), t0, t1);
    if (c.average.count == 0) {
      return Failure{"no sensor samples in the last " +
                     std::to_string(static_cast<int>(captureWindowSec_ * 1000)) + " ms"};
    }
    const Site& site = document_.site();
    const double thetaSV = site.calibrationInfo.calibrated ? site.calibration.thetaSVDeg : 0.0;
    c.calibration = SensorCalibration::fromAlignment(thetaVW0Deg_, c.average.R_ST, thetaSV);
    c.calibration.sensorLatencyMs = site.calibration.sensorLatencyMs;  // the sensor's, it stays
    CalibrationInfo info;
    info.calibrated = true;
    info.createdUtc = utcNow();
    char method[160];
    std::snprintf(method, sizeof method,
                  "visual cue (paper 5.2) in the authoring tool, frame %lld, %d samples, spread "
                  "%.3f deg",
                  static_cast<long long>(feed_.frameIndex()), c.average.count, c.average.spreadDeg);
    info.method = method;
    document_.execute(commands::setCalibration(c.calibration, info));
    realigning_ = false;
    return c;
  }();
  return *lastCapture_;
}

void CalibrationWorkflow::realign() {
  realigning_ = true;
  takeThetaVW0FromSite();
}

void CalibrationWorkflow::nudgeThetaSV(double deltaDeg) {
  setThetaSV(document_.site().calibration.thetaSVDeg + deltaDeg);
}

void CalibrationWorkflow::setThetaSV(double deg) {
  if (!document_.site().calibrationInfo.calibrated) return;
  document_.execute(commands::setThetaSV(deg));
}

std::optional<Mat3> CalibrationWorkflow::calibratedR_VW() const {
  const Site& site = document_.site();
  if (!site.calibrationInfo.calibrated) return std::nullopt;
  const std::optional<Mat3> R_ST = feed_.sensorAtFrame();
  if (!R_ST) return std::nullopt;
  return site.calibration.viewFromSensor(*R_ST);
}

Mat3 CalibrationWorkflow::overlayR_VW() const {
  if (stage() == WorkflowStage::kAligning) return Ry(thetaVW0Deg_);
  return calibratedR_VW().value_or(Ry(thetaVW0Deg_));
}

std::vector<Polyline2> CalibrationWorkflow::overlayPolylines() const {
  return wireframes_.polylinesAt(overlayR_VW());
}

std::optional<double> CalibrationWorkflow::errorVsTruthDeg() const {
  const std::optional<Mat3> R = calibratedR_VW();
  const std::optional<Mat3> truth = feed_.frameTruthR_VW();
  if (!R || !truth) return std::nullopt;
  return rotationAngleDeg(*R, *truth);
}

}  // namespace vantage

namespace vantage {

std::string CalibrationWorkflow::noModelAdvice(const SourceSettings& source) const {
  if (!wireframes_.models().empty()) return "";
  const std::string how =
      source.kind == SourceKind::kSimulator && !source.simulator.manualHead
          ? "The simulated head holds theta_VW^0 = " +
                numberText(source.simulator.initialAzimuthDeg) + " deg for the first " +
                numberText(source.simulator.holdSec) + " s: press Space during the hold."
          : "Point the camera along a direction whose azimuth you know, type it as theta_VW^0 "
            "and press Space.";
  return "No wireframe model: nothing on the image to align to. " + how +
         " Then tune theta_SV with the assistant's landmark clicks (P pauses; Shift+click the "
         "same point in several views, Fit). Or trace a model first: T (View > Trace mode), "
         "with the simulator's head turned by hand (H) or after calibrating, click polylines "
         "along building edges and Save model; it is added to the spot and drawn at once "
         "(or vantage-trace on the panorama, docs/tracing-models.md, then add it in the Site "
         "panel).";
}

}  // namespace vantage
