// The alignment score of the open site, live: how far the drawn wireframe lies from the
// edges of the shown frame (core/calibration/edge_refinement.h), recomputed for each new
// frame and whenever the calibration changes, with its recent history; and the views kept
// for the auto-refine (core/calibration/edge_views.h) as the head looks around. No ground
// truth: what an operator tuning theta_SV in the field can watch.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "core/authoring/calibration_workflow.h"
#include "core/authoring/site_wireframes.h"
#include "core/authoring/source_feed.h"
#include "core/calibration/edge_views.h"
#include "core/site/site_document.h"

namespace vantage {

// One point of the score's history.
struct ScorePoint {
  double tSec = 0.0;  // the frame's time
  double scorePx = 0.0;
  double thetaSVDeg = 0.0;  // the calibration it was drawn with
  bool tuning = false;      // drawn with the calibrated sensor (else at R_VW^0)
};

struct AlignmentScoreOptions {
  size_t historyPoints = 900;  // 30 s at 30 fps
  EdgeScoreOptions score;
  EdgeViewRules views;
};

class AlignmentScore {
 public:
  // The arguments must outlive this object.
  AlignmentScore(const SiteDocument& document, const SourceFeed& feed,
                 const SiteWireframes& wireframes, const CalibrationWorkflow& calibration,
                 const AlignmentScoreOptions& options = {});

  // The session hands in each newly shown frame: the score on it, and (once calibrated) the
  // frame offered as a view. Time going back (a seek, a recording's loop) clears the views.
  void onFrame(const FeedStep& step);
  // Once per UI frame: the score again when the calibration changed since (a nudge while
  // the source is paused).
  void poll();

  // The score of the shown frame with the overlay as drawn; nullopt before a frame or
  // without a model.
  const std::optional<EdgeScore>& current() const { return current_; }
  const std::deque<ScorePoint>& history() const { return history_; }
  void clearHistory() { history_.clear(); }

  const EdgeViewCollector& views() const { return collector_; }
  EdgeViewSpread viewSpread() const;
  void clearViews() { collector_.clear(); }
  // Why the last frame was or was not kept.
  std::optional<ViewOffer> lastOffer() const { return lastOffer_; }

 private:
  void score(bool newFrame);

  const SiteDocument& document_;
  const SourceFeed& feed_;
  const SiteWireframes& wireframes_;
  const CalibrationWorkflow& calibration_;
  AlignmentScoreOptions options_;
  cv::Mat smoothed_;  // the shown frame, smoothedForAlignment
  uint64_t scoredRevision_ = 0;
  std::optional<EdgeScore> current_;
  std::deque<ScorePoint> history_;
  EdgeViewCollector collector_;
  std::optional<ViewOffer> lastOffer_;
  // The sensor's azimuth unwrapped over every sample seen (EdgeView::azimuthTurnedDeg).
  double turnedDeg_ = 0.0;
  std::optional<double> lastAzimuthDeg_;
};

}  // namespace vantage
