// The calibration workflow of paper 5.2 on the open site: choose theta_VW^0 (typed, or a cue
// clicked to the centre column), align, capture R_ST^0, tune theta_SV; realign for a new
// capture. Every change of the calibration is a command of the site document.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/project_file.h"
#include "core/authoring/site_wireframes.h"
#include "core/authoring/source_feed.h"
#include "core/sensor/sensor_calibration.h"
#include "core/sensor/sensor_track.h"
#include "core/site/site_document.h"

namespace vantage {

enum class WorkflowStage {
  kAligning,  // the wireframe is drawn at R_VW^0; Space captures R_ST^0
  kTuning,    // the wireframe follows the calibrated sensor; theta_SV is tuned
};

// What a capture measured and the calibration it gave.
struct Capture {
  SensorAverage average;
  SensorCalibration calibration;
};

class CalibrationWorkflow {
 public:
  // document, feed and wireframes must outlive this object. thetaVW0Deg: the initial pose
  // to align with.
  CalibrationWorkflow(SiteDocument& document, const SourceFeed& feed,
                      const SiteWireframes& wireframes, double captureWindowSec,
                      double thetaVW0Deg);

  WorkflowStage stage() const;
  double thetaVW0Deg() const { return thetaVW0Deg_; }
  void setThetaVW0Deg(double deg);
  // Picks theta_VW^0 so that the cue at `pixel` (seen with the wireframe at R_VW^0) is
  // centred horizontally.
  void centreCueAt(const Vec2& pixel);
  // theta_VW^0 of the site's calibration, when it has one (after the site was replaced).
  void takeThetaVW0FromSite();

  // Averages the sensor over the capture window ending at the shown frame and calibrates
  // (SensorCalibration::fromAlignment, keeping the current theta_SV): one undo step.
  Result<Capture> capture();
  const std::optional<Result<Capture>>& lastCapture() const { return lastCapture_; }
  // Back to aligning (the calibration stays until the next capture).
  void realign();
  void nudgeThetaSV(double deltaDeg);  // consecutive nudges merge into one undo step
  void setThetaSV(double deg);

  // The orientation the wireframe is drawn at: R_VW^0 while aligning, else the calibrated
  // sensor at the shown frame (R_VW^0 when there is no sensor sample yet).
  Mat3 overlayR_VW() const;
  std::vector<Polyline2> overlayPolylines() const;
  // The sensor's calibrated orientation at the shown frame, when calibrated and sampled.
  std::optional<Mat3> calibratedR_VW() const;
  // How to align when the site has no wireframe model, so that nothing on the image shows
  // R_VW^0 (the calibration panel says it); "" when a model is drawn. `source`: what runs.
  std::string noModelAdvice(const SourceSettings& source) const;
  // The angle between the calibrated orientation and the source's truth (the simulator).
  std::optional<double> errorVsTruthDeg() const;

 private:
  SiteDocument& document_;
  const SourceFeed& feed_;
  const SiteWireframes& wireframes_;
  double captureWindowSec_;
  double thetaVW0Deg_;
  bool realigning_ = false;
  std::optional<Result<Capture>> lastCapture_;
};

}  // namespace vantage
