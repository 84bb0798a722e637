#include "core/authoring/verification_run.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace vantage {

VerificationRun::VerificationRun(const SiteDocument& document, const SourceFeed& feed)
    : document_(document), feed_(feed) {}

VerificationRun::~VerificationRun() = default;

Status VerificationRun::start() {
  live_.reset();
  stoppedScores_.clear();
  shownWarnings_.clear();
  shownAtFrames_ = 0;
  const Site& site = document_.site();
  if (!site.calibrationInfo.calibrated) return Failure{"calibrate first"};
  const bool any = std::any_of(site.landmarks.begin(), site.landmarks.end(),
                               [](const Landmark& lm) { return lm.enabled; });
  if (!any) return Failure{"no enabled landmark"};
  live_ = std::make_unique<LiveVerification>(site);
  live_->addSensor(feed_.sensorHistory());
  return Done{};
}

void VerificationRun::stop() {
  if (!live_) return;
  stoppedScores_ = live_->scoreLog();
  live_.reset();
  refreshShownWarnings();
}

const LandmarkScoreLog& VerificationRun::scoreLog() const {
  return live_ ? live_->scoreLog() : stoppedScores_;
}

std::vector<SiteWarning> VerificationRun::scoreWarnings() const {
  return scoreDriftWarnings(document_.site(), scoreLog(), "this verification run");
}

void VerificationRun::refreshShownWarnings() {
  shownWarnings_ = scoreWarnings();
  shownAtFrames_ = scoreLog().frames();
}

const LiveVerification& VerificationRun::live() const {
  assert(live_);
  return *live_;
}

void VerificationRun::injectDrift(double azimuthDeg) {
  if (live_) live_->injectDrift(azimuthDeg);
}

std::optional<Mat3> VerificationRun::correctedR_VW() const {
  if (!live_ || !feed_.hasFrame()) return std::nullopt;
  return live_->correctedOrientation(feed_.frameTNs());
}

double VerificationRun::residualDeg(double residualPx) const {
  return residualPx * radToDeg(std::atan(1.0 / document_.site().camera.fx));
}

void VerificationRun::onFrame(const FeedStep& step) {
  if (!live_) return;
  // The compensator takes samples in time order only: after a seek back (or a recording's
  // loop) it starts again with the same site.
  if (step.wentBack) live_ = std::make_unique<LiveVerification>(document_.site());
  live_->addSensor(step.newSamples);
  const std::optional<Mat3> truth = feed_.frameTruthR_VW();
  live_->addFrame(feed_.frameTNs(), feed_.frameImage(), truth);
}

void VerificationRun::poll() {
  if (!live_) return;
  live_->poll();
  constexpr int64_t kShownEveryFrames = 30;
  if (live_->scoreLog().frames() >= shownAtFrames_ + kShownEveryFrames) refreshShownWarnings();
}

void VerificationRun::flush() {
  if (!live_) return;
  live_->flush();
  live_->poll();
}

}  // namespace vantage
