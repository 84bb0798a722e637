#include "core/authoring/alignment_score.h"

namespace vantage {

AlignmentScore::AlignmentScore(const SiteDocument& document, const SourceFeed& feed,
                               const SiteWireframes& wireframes,
                               const CalibrationWorkflow& calibration,
                               const AlignmentScoreOptions& options)
    : document_(document),
      feed_(feed),
      wireframes_(wireframes),
      calibration_(calibration),
      options_(options),
      collector_(options.views) {}

void AlignmentScore::onFrame(const FeedStep& step) {
  if (step.wentBack) {
    // The views' times and turned angles would no longer line up with the new ones.
    collector_.clear();
    history_.clear();
    lastAzimuthDeg_.reset();
  }
  for (const SensorSample& s : step.newSamples) {
    const double az = toEuler(toMatrix(s.R_ST)).azimuthDeg;
    if (lastAzimuthDeg_) turnedDeg_ += angleDiffDeg(az, *lastAzimuthDeg_);
    lastAzimuthDeg_ = az;
  }
  if (wireframes_.models().empty() || !feed_.hasFrame()) {
    current_.reset();
    return;
  }
  smoothed_ = smoothedForAlignment(feed_.frameImage());
  score(true);
}

void AlignmentScore::poll() {
  if (smoothed_.empty() || !feed_.hasFrame()) return;
  if (document_.revision() != scoredRevision_) score(false);
}

void AlignmentScore::score(bool newFrame) {
  const Site& site = document_.site();
  const PinholeCamera camera(site.camera);
  if (smoothed_.size() != cv::Size(camera.width(), camera.height())) {
    current_.reset();  // a frame of another size than the site's camera: nothing to compare
    return;
  }
  current_ = edgeScore(wireframes_.models(), camera, calibration_.overlayR_VW(), site.viewpointW,
                       smoothed_, options_.score);
  scoredRevision_ = document_.revision();
  const bool tuning = calibration_.stage() == WorkflowStage::kTuning;
  history_.push_back(ScorePoint{static_cast<double>(feed_.frameTNs()) * 1e-9, current_->meanPx,
                                site.calibration.thetaSVDeg, tuning});
  while (history_.size() > options_.historyPoints) history_.pop_front();
  if (newFrame && tuning)
    lastOffer_ = collector_.offer(feed_.frameTNs(), smoothed_, feed_.sensorHistory(),
                                  current_->withEdge, turnedDeg_);
}

EdgeViewSpread AlignmentScore::viewSpread() const {
  return collector_.spread(document_.site().calibration);
}

}  // namespace vantage
