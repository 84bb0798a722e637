// Live verification on the open site: the runtime's DriftCompensator (core/replay's
// LiveVerification) tracking the site's enabled landmarks on the frames the tool shows,
// started and stopped by the operator, with injected drift to watch it pulled back.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/source_feed.h"
#include "core/replay/live_verification.h"
#include "core/site/site_document.h"

namespace vantage {

class VerificationRun {
 public:
  // The arguments must outlive this object.
  VerificationRun(const SiteDocument& document, const SourceFeed& feed);
  ~VerificationRun();

  // Starts tracking the site's enabled landmarks (restarted with the current site when
  // running); fails when not calibrated or without enabled landmarks.
  Status start();
  void stop();
  bool running() const { return live_ != nullptr; }
  // What the tracking shows; only while running().
  const LiveVerification& live() const;
  // Adds an azimuth offset to the correction (the matches then pull it back); no-op when
  // not running.
  void injectDrift(double azimuthDeg);
  // The landmarks' match scores of the run (the one running, else the last one stopped) and
  // the warnings they give about landmarks on things that move; empty before a first run.
  const LandmarkScoreLog& scoreLog() const;
  std::vector<SiteWarning> scoreWarnings() const;
  // The same as of the last second of frames, for a view drawn every frame (the medians
  // take a pass over every match kept).
  const std::vector<SiteWarning>& shownScoreWarnings() const { return shownWarnings_; }
  // The corrected orientation at the shown frame while running.
  std::optional<Mat3> correctedR_VW() const;
  // A residual in image px as an angle in degrees (the angle of one px at the image centre).
  double residualDeg(double residualPx) const;

  // The session hands in each newly shown frame, and polls once per UI frame.
  void onFrame(const FeedStep& step);
  void poll();
  // Blocks until the matcher has processed every frame handed in, then polls (tests only).
  void flush();

 private:
  const SiteDocument& document_;
  const SourceFeed& feed_;
  std::unique_ptr<LiveVerification> live_;
  void refreshShownWarnings();

  LandmarkScoreLog stoppedScores_;  // the last run's, once stopped
  std::vector<SiteWarning> shownWarnings_;
  int64_t shownAtFrames_ = 0;  // scoreLog().frames() when shownWarnings_ was made
};

}  // namespace vantage
