// Landmarks of the open site (paper 3.2-3.3), captured at the calibrated orientation of the
// shown frame: landmarks mode, the selection, add (a click refined to the corner nearby),
// nudge, recapture, rename, enable, delete; the automatic selector's suggestions; the
// azimuth coverage. Every edit is a command of the site document.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/calibration_workflow.h"
#include "core/authoring/source_feed.h"
#include "core/site/site_document.h"
#include "core/vision/landmark_selector.h"

namespace vantage {

// One azimuth sector of the coverage strip.
struct CoverageSector {
  double fromDeg = 0.0, toDeg = 0.0;  // azimuth, [-180, 180)
  int landmarks = 0;                  // enabled landmarks in it
};

// The widest run of sectors without a landmark, and the turn that faces its middle.
struct CoverageGap {
  double fromDeg = 0.0, toDeg = 0.0;  // azimuth, counter-clockwise from fromDeg to toDeg
  double widthDeg = 0.0;
  double turnLeftDeg = 0.0;  // from the view's centre to the gap's middle; negative: right
};
// nullopt when every sector has a landmark (or none has: then any way is as good).
std::optional<CoverageGap> widestCoverageGap(const std::vector<CoverageSector>& sectors,
                                             double viewCentreDeg);

class LandmarkEditor {
 public:
  // The arguments must outlive this object.
  LandmarkEditor(SiteDocument& document, const SourceFeed& feed,
                 const CalibrationWorkflow& calibration);

  // Landmarks mode: clicks in the image add landmarks and the arrows nudge the selected one.
  bool mode() const { return mode_; }
  void setMode(bool on) { mode_ = on; }
  void toggleMode() { mode_ = !mode_; }

  // A click in landmarks mode at `pixel`: accepts the suggestion drawn within nearPx, else
  // selects the landmark drawn within nearPx, else adds a landmark there (snapped).
  Status click(const Vec2& pixel, double nearPx);
  // The clicked pixel refined: the strongest Shi-Tomasi corner within snapRadiusPx, at
  // sub-pixel precision (cv::cornerSubPix); the click itself when none is near.
  Vec2 refinePixel(const Vec2& pixel, double snapRadiusPx = 4.0) const;
  // Captures a landmark at `pixel` of the shown frame (refined when snap), adds it and
  // selects it: one undo step. Its id, or why not (not calibrated, near the border...).
  Result<int> addAt(const Vec2& pixel, bool snap = true);

  std::optional<int> selected() const { return selected_; }
  void select(std::optional<int> id) { selected_ = id; }
  // Esc: no landmark selected, no suggestions.
  void deselect();
  const Landmark* find(int id) const;  // null when there is none
  // Where a landmark is seen in the shown frame at the calibrated orientation.
  std::optional<Vec2> pixelOf(int id) const;

  void remove(int id);
  void rename(int id, const std::string& label);
  void setEnabled(int id, bool enabled);
  // Captures the template again from the shown frame where the landmark is seen now.
  Status recapture(int id);
  // Every landmark captured again from the shown frame at the calibrated orientation,
  // through `camera` with `matcher`'s template size (what a change of either needs; the
  // frame must be that camera's). Directions, ids, labels and enabled stay; a landmark
  // that cannot be captured in this frame (out of view, at the border) is in `missed` with
  // the reason. Fails when there is no frame or no calibrated orientation.
  struct Recaptured {
    std::vector<Landmark> landmarks;
    std::vector<std::pair<int, std::string>> missed;  // id, why
  };
  Result<Recaptured> recaptureAll(const CameraIntrinsics& camera, const SiteMatcher& matcher) const;
  // Moves the landmark by deltaPx in the shown frame and recaptures it there; consecutive
  // nudges of one landmark are one undo step.
  Status nudge(int id, const Vec2& deltaPx);

  // Suggestions of the automatic selector on the shown frame (chosen to fill the azimuth
  // sectors the existing landmarks leave empty); accepted ones become landmarks.
  const std::vector<LandmarkCandidate>& suggestions() const { return suggestions_; }
  Result<int> suggest(int count);              // how many were found
  Result<int> acceptSuggestion(size_t index);  // the new landmark's id
  Result<int> acceptAllSuggestions();          // one undo step; how many were added
  void rejectSuggestion(size_t index);
  void clearSuggestions() { suggestions_.clear(); }

  // Enabled landmarks per azimuth sector (sectors of 360 / count deg from -180).
  std::vector<CoverageSector> coverage(int sectors) const;
  // The azimuth span of the current view: centre and half width in degrees.
  std::pair<double, double> viewAzimuthSpanDeg() const;

 private:
  cv::Mat greyFrame() const;
  Result<Landmark> captureAt(const Vec2& pixel) const;
  Result<Landmark> recaptured(int id, const Vec2& deltaPx) const;

  SiteDocument& document_;
  const SourceFeed& feed_;
  const CalibrationWorkflow& calibration_;
  bool mode_ = false;
  std::optional<int> selected_;
  std::vector<LandmarkCandidate> suggestions_;
};

}  // namespace vantage
