#include "core/replay/live_verification.h"

namespace vantage {

namespace {

std::vector<Landmark> enabledLandmarks(const Site& site) {
  std::vector<Landmark> out;
  for (const Landmark& lm : site.landmarks)
    if (lm.enabled) out.push_back(lm);
  return out;
}

}  // namespace

LiveVerification::LiveVerification(const Site& site) : camera_(site.camera) {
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
  if (truthR_VW) {
    truth_.emplace_back(tNs, *truthR_VW);
    while (truth_.size() > 64) truth_.pop_front();
  }
  compensator_->addFrame(tNs, image);
}

void LiveVerification::poll() {
  std::optional<FrameResult> r = compensator_->takeResult();
  if (!r) return;
  VerificationSample s;
  s.tNs = r->tNs;
  s.correction = r->after;
  s.used = r->used;
  for (const auto& [tNs, R_true] : truth_) {
    if (tNs != r->tNs) continue;
    const std::optional<Mat3> R_sensor = compensator_->sensorOrientation(tNs);
    if (!R_sensor) break;
    s.uncorrected = registrationError(camera_, *R_sensor, R_true);
    s.corrected = registrationError(camera_, r->after.apply(*R_sensor), R_true);
    break;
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
