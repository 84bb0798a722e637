#include "core/replay/live_verification.h"

#include <algorithm>

#include "core/replay/replay_frame.h"

namespace vantage {

namespace {

std::vector<Landmark> enabledLandmarks(const Site& site) {
  std::vector<Landmark> out;
  for (const Landmark& lm : site.landmarks)
    if (lm.enabled) out.push_back(lm);
  return out;
}

}  // namespace

LiveVerification::LiveVerification(const Site& site)
    : checkPoints_(site), options_(site.matcher.compensator) {
  std::vector<Landmark> lms = enabledLandmarks(site);
  landmarks_ = static_cast<int>(lms.size());
  compensator_ = std::make_unique<DriftCompensator>(site.camera, site.calibration, std::move(lms),
                                                    site.matcher.compensator, true);
}

LiveVerification::~LiveVerification() = default;

void LiveVerification::addSensor(const std::vector<SensorSample>& samples) {
  for (const SensorSample& s : samples) compensator_->addSensorSample(s);
}

void LiveVerification::addFrame(int64_t tNs, const cv::Mat& image,
                                const std::optional<Mat3>& truthR_VW) {
  if (image.empty()) return;
  frames_.push_back({tNs, compensator_->sensorOrientation(tNs), truthR_VW});
  while (frames_.size() > 64) frames_.pop_front();
  compensator_->addFrame(tNs, image);
}

void LiveVerification::poll() {
  std::optional<FrameResult> r = compensator_->takeResult();
  if (!r) return;
  scoreLog_.add(*r);
  std::optional<Mat3> sensorR_VW, trueR_VW;
  const auto f = std::find_if(frames_.begin(), frames_.end(),
                              [&](const HandedIn& h) { return h.tNs == r->tNs; });
  if (f != frames_.end()) {
    sensorR_VW = f->sensorR_VW;
    trueR_VW = f->trueR_VW;
  } else {
    sensorR_VW = compensator_->sensorOrientation(r->tNs);
  }
  const ReplayFrame record = recordFrame(checkPoints_, r->tNs, r, r->after, sensorR_VW, trueR_VW);
  VerificationSample s;
  s.tNs = record.tNs;
  s.correction = record.correction;
  s.used = record.used;
  s.checkPoints = record.checkPoints;
  if (record.hasTruth && record.checkPoints > 0) {
    s.uncorrected = record.uncorrected;
    s.corrected = record.corrected;
  }
  history_.push_back(s);
  while (history_.size() > kHistory) history_.pop_front();
  last_ = std::move(r);
}

std::optional<Mat3> LiveVerification::sensorOrientation(int64_t tNs) const {
  return compensator_->sensorOrientation(tNs);
}

std::optional<Mat3> LiveVerification::correctedOrientation(int64_t tNs) const {
  return compensator_->correctedOrientation(tNs);
}

void LiveVerification::injectDrift(double azimuthDeg, double pitchDeg) {
  DriftCorrection c = compensator_->correction();
  c.azimuthDeg += azimuthDeg;
  c.pitchDeg += pitchDeg;
  compensator_->setCorrection(c);
}

DriftCorrection LiveVerification::correction() const { return compensator_->correction(); }

CompensatorStats LiveVerification::stats() const { return compensator_->stats(); }

void LiveVerification::flush() { compensator_->flush(); }

}  // namespace vantage
