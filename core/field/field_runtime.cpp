#include "core/field/field_runtime.h"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "core/io/sensor_line.h"
#include "core/site/site_file.h"
#include "core/site/site_readiness.h"
#include "core/util/message_text.h"

namespace vantage {
namespace {

std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

std::string FieldRuntimeOptions::check() const {
  if (compensator) {
    if (std::string e = compensator->check(); !e.empty()) return "compensator: " + e;
  }
  if (prediction.rateBaselineNs <= 0) return "prediction.rateBaselineNs must be positive";
  if (prediction.maxPredictionNs < 0) return "prediction.maxPredictionNs must not be negative";
  if (prediction.maxRateGapNs < prediction.rateBaselineNs)
    return "prediction.maxRateGapNs must be at least rateBaselineNs";
  if (sensorTimeoutNs <= 0 || cameraTimeoutNs <= 0 || faultHoldNs < 0 || maxSampleGapNs <= 0)
    return "timeouts must be positive";
  if (maxWaitingFrames < 1) return "maxWaitingFrames must be at least 1";
  return {};
}

FieldRuntime::FieldRuntime(const Site& site, const std::string& siteName,
                           const FieldRuntimeOptions& options)
    : site_(site), siteName_(siteName), options_(options), predictor_(options.prediction) {
  if (std::string p = siteRuntimeProblem(site_, siteName_); !p.empty()) throw FieldRuntimeError(p);
  if (std::string e = options_.check(); !e.empty())
    throw FieldRuntimeError("field runtime options: " + e);
  compensatorOptions_ = options_.compensator ? *options_.compensator : site_.matcher.compensator;
  std::vector<Landmark> enabled;
  for (const Landmark& lm : site_.landmarks)
    if (lm.enabled) enabled.push_back(lm);
  landmarksEnabled_ = static_cast<int>(enabled.size());
  compensator_ = std::make_unique<DriftCompensator>(site_.camera, site_.calibration,
                                                    std::move(enabled), compensatorOptions_,
                                                    /*dropFramesWhenBusy=*/true);
}

std::unique_ptr<FieldRuntime> FieldRuntime::open(const std::string& sitePath,
                                                 const FieldRuntimeOptions& options) {
  return std::make_unique<FieldRuntime>(loadSite(sitePath), sitePath, options);
}

FieldRuntime::~FieldRuntime() = default;

int64_t FieldRuntime::inputTimeLocked() const {
  int64_t t = newestSampleTNs_.value_or(0);
  if (newestFrameTNs_) t = std::max(t, *newestFrameTNs_);
  return t;
}

void FieldRuntime::refuseLocked(std::string why, int64_t& counter, std::optional<int64_t>& when) {
  ++counter;
  when = inputTimeLocked();
  lastProblem_ = std::move(why);
}

FieldInput FieldRuntime::addSensorSample(const SensorSample& sample, std::string* why) {
  std::lock_guard<std::mutex> lock(mutex_);
  const Quat& q = sample.R_ST;
  std::string problem;
  FieldInput verdict = FieldInput::kInvalid;
  const std::string at = "sensor sample at t_ns " + std::to_string(sample.tNs) + ": ";
  const double norm = q.norm();
  if (!std::isfinite(q.w()) || !std::isfinite(q.x()) || !std::isfinite(q.y()) ||
      !std::isfinite(q.z())) {
    problem = at + "the quaternion is not finite";
  } else if (!(std::fabs(norm - 1.0) <= kSensorQuatNormTolerance)) {
    problem = at + "quaternion norm " + numberText(norm) + " is not within " +
              numberText(kSensorQuatNormTolerance) + " of 1";
  } else if (newestSampleTNs_ && sample.tNs <= *newestSampleTNs_) {
    problem = at + "not after the newest sample's " + std::to_string(*newestSampleTNs_) +
              " (out of order)";
    verdict = FieldInput::kOutOfOrder;
  }
  if (!problem.empty()) {
    if (why) *why = problem;
    refuseLocked(std::move(problem), samplesRefused_, sampleRefusedAt_);
    return verdict;
  }
  SensorSample s = sample;
  s.R_ST = q.normalized();
  compensator_->addSensorSample(s);
  predictor_.add(s);
  newestSampleTNs_ = s.tNs;
  recentSampleTNs_.push_back(s.tNs);
  while (recentSampleTNs_.front() < s.tNs - 2 * options_.maxSampleGapNs - 1'000'000'000)
    recentSampleTNs_.pop_front();
  ++samples_;
  if (!waiting_.empty() && waiting_.front().tNs <= s.tNs) handWaitingLocked();
  if (why) why->clear();
  return FieldInput::kTaken;
}

FieldInput FieldRuntime::addFrame(int64_t tNs, const cv::Mat& image, std::string* why) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string problem;
  FieldInput verdict = FieldInput::kInvalid;
  const CameraIntrinsics& k = site_.camera;
  if (image.empty() || image.type() != CV_8UC1) {
    problem = "frame at t_ns " + std::to_string(tNs) +
              ": expected 8-bit grey (OpenCV type CV_8UC1), got type " +
              std::to_string(image.type()) + (image.empty() ? " (empty)" : "");
  } else if (image.cols != k.width || image.rows != k.height) {
    problem = "frame at t_ns " + std::to_string(tNs) + " is " + sizeText(image.cols, image.rows) +
              ", the site's camera is " + sizeText(k.width, k.height);
    verdict = FieldInput::kWrongSize;
  } else if (newestFrameTNs_ && tNs <= *newestFrameTNs_) {
    problem = "frame at t_ns " + std::to_string(tNs) + " is not after the previous frame's " +
              std::to_string(*newestFrameTNs_);
    verdict = FieldInput::kOutOfOrder;
  }
  if (!problem.empty()) {
    if (why) *why = problem;
    refuseLocked(std::move(problem), framesRefused_, frameRefusedAt_);
    return verdict;
  }
  waiting_.push_back(PendingFrame{tNs, image.clone()});
  if (waiting_.size() > options_.maxWaitingFrames) {
    waiting_.pop_front();
    ++framesDropped_;
  }
  newestFrameTNs_ = tNs;
  ++frames_;
  if (newestSampleTNs_ && *newestSampleTNs_ >= tNs) handWaitingLocked();
  if (why) why->clear();
  return FieldInput::kTaken;
}

// Whether samples on both sides of tNs, at most maxSampleGapNs apart, have arrived.
bool FieldRuntime::bracketedLocked(int64_t tNs) const {
  const auto after = std::lower_bound(recentSampleTNs_.begin(), recentSampleTNs_.end(), tNs);
  if (after == recentSampleTNs_.end()) return false;
  if (*after == tNs) return true;
  if (after == recentSampleTNs_.begin()) return false;
  return *after - *std::prev(after) <= options_.maxSampleGapNs;
}

// The newest waiting frame a sample has reached goes to the matcher (older ones are
// dropped: the matcher wants the newest view), unless it fell in a gap of the sensor's,
// where its orientation would be a guess: a frame matched against the wrong orientation
// folds the head's unseen motion into the drift correction.
void FieldRuntime::handWaitingLocked() {
  if (!newestSampleTNs_) return;
  std::optional<PendingFrame> newestCovered;
  while (!waiting_.empty() && waiting_.front().tNs <= *newestSampleTNs_) {
    if (newestCovered) ++framesDropped_;
    newestCovered = std::move(waiting_.front());
    waiting_.pop_front();
  }
  if (!newestCovered) return;
  if (bracketedLocked(newestCovered->tNs)) {
    compensator_->addFrame(newestCovered->tNs, newestCovered->image);
  } else {
    ++framesDropped_;
  }
}

void FieldRuntime::noteRefusedSample(const std::string& why) {
  std::lock_guard<std::mutex> lock(mutex_);
  refuseLocked(why, samplesRefused_, sampleRefusedAt_);
}

void FieldRuntime::absorbResultsLocked() const {
  if (std::optional<FrameResult> r = compensator_->takeResult()) {
    landmarksVisible_ = r->visible;
    landmarksUsed_ = r->used;
    reacquiring_ = r->reacquiring;
    if (r->updated) lastUpdateTNs_ = r->tNs;
  }
}

uint32_t FieldRuntime::faultsLocked(int64_t nowNs) const {
  uint32_t faults = 0;
  auto recent = [&](const std::optional<int64_t>& at) {
    return at && nowNs - *at < options_.faultHoldNs;
  };
  if (!newestSampleTNs_ || nowNs - *newestSampleTNs_ > options_.sensorTimeoutNs)
    faults |= kFaultSensorSilent;
  if (!newestFrameTNs_ || nowNs - *newestFrameTNs_ > options_.cameraTimeoutNs)
    faults |= kFaultCameraSilent;
  if (recent(sampleRefusedAt_)) faults |= kFaultSensorRejected;
  if (recent(frameRefusedAt_)) faults |= kFaultFrameRefused;
  return faults;
}

std::optional<FieldPose> FieldRuntime::poseAt(int64_t tNs) const {
  FieldPose pose;
  pose.tNs = tNs;
  std::optional<SensorPrediction> predicted;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!newestSampleTNs_) return std::nullopt;
    // The sensor lags the camera by its latency: the pose at tNs is the sample stamped
    // tNs + latency (as DriftCompensator::sensorOrientation has it).
    const int64_t sensorTNs = tNs + site_.calibration.sensorLatencyNs();
    if (sensorTNs > *newestSampleTNs_) predicted = predictor_.predict(sensorTNs);
    pose.sensorTNs = std::min(sensorTNs, *newestSampleTNs_);
    absorbResultsLocked();
    pose.landmarksUsed = landmarksUsed_;
    if (lastUpdateTNs_) pose.sinceUpdateSec = static_cast<double>(tNs - *lastUpdateTNs_) * 1e-9;
    pose.faults = faultsLocked(tNs);
  }
  Mat3 R_sensor;
  if (predicted) {
    R_sensor = site_.calibration.viewFromSensor(toMatrix(predicted->R_ST));  // eq. (5)
    pose.sensorTNs = predicted->newestTNs;
    pose.predictedNs = predicted->aheadNs;
    pose.predictionCapped = predicted->capped;
  } else {
    const std::optional<Mat3> R = compensator_->sensorOrientation(tNs);
    if (!R) return std::nullopt;
    R_sensor = *R;
  }
  const Mat3 R_corrected = compensator_->correction().apply(R_sensor);
  pose.R_VW = toQuat(R_corrected);
  pose.R_VW_sensor = toQuat(R_sensor);
  pose.correctionDeg = rotationAngleDeg(R_corrected, R_sensor);
  return pose;
}

FieldStatus FieldRuntime::status(int64_t nowNs) const {
  FieldStatus s;
  std::optional<int64_t> newestSample;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    absorbResultsLocked();
    s.landmarksEnabled = landmarksEnabled_;
    s.landmarksVisible = landmarksVisible_;
    s.landmarksUsed = landmarksUsed_;
    s.reacquiring = reacquiring_;
    if (lastUpdateTNs_) s.sinceUpdateSec = static_cast<double>(nowNs - *lastUpdateTNs_) * 1e-9;
    s.samples = samples_;
    s.samplesRefused = samplesRefused_;
    s.frames = frames_;
    s.framesRefused = framesRefused_;
    s.newestSampleTNs = newestSampleTNs_;
    s.newestFrameTNs = newestFrameTNs_;
    s.lastProblem = lastProblem_;
    s.framesDropped = framesDropped_;
    s.faults = faultsLocked(nowNs);
    newestSample = newestSampleTNs_;
  }
  const CompensatorStats stats = compensator_->stats();
  s.framesProcessed = stats.framesProcessed;
  s.framesDropped += stats.framesDropped;
  s.updates = stats.updates;
  s.correction = compensator_->correction();
  if (newestSample) {
    if (std::optional<FieldPose> p = poseAt(*newestSample)) s.correctionDeg = p->correctionDeg;
  }
  return s;
}

void FieldRuntime::flush() {
  compensator_->flush();
  std::lock_guard<std::mutex> lock(mutex_);
  absorbResultsLocked();
}

}  // namespace vantage
