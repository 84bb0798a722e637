// The calibration assistant's correspondences on the open site (beyond the paper): a picked
// wireframe vertex (or a landmark point of unknown direction) and where it is seen, at
// several head orientations; the fit of theta_SV (or the whole mounting) and its application
// as one undo step.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/calibration_workflow.h"
#include "core/authoring/site_wireframes.h"
#include "core/authoring/source_feed.h"
#include "core/calibration/calibration_assistant.h"
#include "core/site/site_document.h"

namespace vantage {

// What a fit needs and what the observations so far give: shown before Fit.
struct AssistantReadiness {
  int observations = 0;
  int needed = kMinCalibrationObservations;
  int views = 0;  // distinct head orientations among them (more than 1 deg apart)
  // The spread of the camera's pitch and roll over those views (theta_SV shows only when the
  // head is not level, so the spread is what makes it observable).
  double pitchSpreadDeg = 0.0, rollSpreadDeg = 0.0;
  std::string advice;  // what to do next; "" when a fit can be tried
};

// Pitch spread at which the views start to pin theta_SV down.
inline constexpr double kHelpfulPitchSpreadDeg = 10.0;

class AssistantObservations {
 public:
  // The arguments must outlive this object.
  AssistantObservations(SiteDocument& document, const SourceFeed& feed,
                        const SiteWireframes& wireframes, const CalibrationWorkflow& calibration);

  // A click on the image while tuning: with landmarkPoint (Shift) an observation of the
  // current landmark point; else the vertex drawn near is picked, or, with one picked (or
  // none near), where the picked vertex (landmark point) is seen.
  void click(const Vec2& pixel, bool landmarkPoint);
  // Picks the wireframe vertex drawn nearest to `pixel` (within radiusPx) as the point of
  // the next observation; false when none is near.
  bool pickVertex(const Vec2& pixel, double radiusPx = 12.0);
  std::optional<int> pickedVertex() const { return pickedVertex_; }
  // Where the picked vertex is drawn in the shown frame (the overlay's orientation).
  std::optional<Vec2> pickedVertexPixel() const;
  void clearPickedVertex() { pickedVertex_.reset(); }
  // Records where the picked vertex (or, with no vertex picked, the current landmark
  // point) is seen at `pixel` in the shown frame, with the sensor at that frame.
  Status addObservation(const Vec2& pixel);
  void newLandmarkPoint() { ++landmarkPointId_; }
  int landmarkPointId() const { return landmarkPointId_; }
  void removeLastObservation();
  void removeObservation(size_t index);  // the last fit's residuals no longer apply: cleared
  void clearObservations();
  // The models or the viewpoint changed: the picked vertex and the observations of vertices
  // (whose directions came from the old geometry) go, with the fit; how many went.
  size_t forgetModelGeometry();
  AssistantReadiness readiness() const;
  // Where observation `index`'s point is in the shown frame: the ray it was seen along,
  // turned with the head since (the overlay's orientation now); nullopt behind the camera.
  std::optional<Vec2> observationPixelNow(size_t index) const;
  const std::vector<CalibrationObservation>& observations() const { return observations_; }

  // Fits the calibration to the observations; lastFit() has the residuals either way.
  Status fit(CalibrationRefinement refinement);
  const std::optional<CalibrationFit>& lastFit() const { return lastFit_; }
  Status applyFit();  // one undo step

 private:
  SiteDocument& document_;
  const SourceFeed& feed_;
  const SiteWireframes& wireframes_;
  const CalibrationWorkflow& calibration_;
  std::optional<int> pickedVertex_;
  int landmarkPointId_ = 1000000;
  std::vector<CalibrationObservation> observations_;
  std::optional<CalibrationFit> lastFit_;
};

}  // namespace vantage
