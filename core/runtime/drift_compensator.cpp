#include "core/runtime/drift_compensator.h"

#include <algorithm>

#include "core/sensor/sensor_extrapolation.h"

namespace vantage {

namespace {

// Sensor history kept for interpolation; frames older than this get the oldest sample.
constexpr int64_t kHistoryNs = 10'000'000'000;

}  // namespace

DriftCompensator::DriftCompensator(const CameraIntrinsics& camera,
                                   const SensorCalibration& calibration,
                                   std::vector<Landmark> landmarks,
                                   const CompensatorOptions& options, bool dropFramesWhenBusy)
    : calibration_(calibration),
      dropFramesWhenBusy_(dropFramesWhenBusy),
      corrector_(std::make_unique<DriftCorrector>(camera, std::move(landmarks), options)) {
  worker_ = std::thread([this] { run(); });
}

DriftCompensator::~DriftCompensator() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  idle_.notify_all();
  worker_.join();
}

void DriftCompensator::addSensorSample(const SensorSample& sample) {
  std::lock_guard<std::mutex> lock(sensorMutex_);
  if (!samples_.empty() && sample.tNs <= samples_.back().tNs) return;
  samples_.push_back(sample);
  // Trim in batches so the vector is not shifted on every sample.
  if (samples_.size() > 4096 && samples_.back().tNs - samples_.front().tNs > 2 * kHistoryNs) {
    const int64_t keepFrom = samples_.back().tNs - kHistoryNs;
    const auto first = std::lower_bound(samples_.begin(), samples_.end(), keepFrom,
                                        [](const SensorSample& s, int64_t t) { return s.tNs < t; });
    samples_.erase(samples_.begin(), first);
  }
}

std::optional<Quat> DriftCompensator::sensorAt(int64_t tNs) const {
  // The sample stamped t + latency is the orientation the camera had at t; past the newest
  // sample (a frame between two samples, or a lagging sensor) the turn is continued.
  std::lock_guard<std::mutex> lock(sensorMutex_);
  return sensorAtOrAhead(samples_, tNs + calibration_.sensorLatencyNs());
}

std::optional<Mat3> DriftCompensator::sensorOrientation(int64_t tNs) const {
  const std::optional<Quat> q = sensorAt(tNs);
  if (!q) return std::nullopt;
  return calibration_.viewFromSensor(toMatrix(*q));  // eq. (5)
}

std::optional<Mat3> DriftCompensator::correctedOrientation(int64_t tNs) const {
  const std::optional<Mat3> R = sensorOrientation(tNs);
  if (!R) return std::nullopt;
  return correction().apply(*R);
}

void DriftCompensator::addFrame(int64_t tNs, const cv::Mat& image) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!dropFramesWhenBusy_) idle_.wait(lock, [this] { return !pending_ || stop_; });
  if (pending_) ++stats_.framesDropped;
  pending_ = PendingFrame{tNs, image.clone()};
  lock.unlock();
  wake_.notify_one();
}

DriftCorrection DriftCompensator::correction() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return correction_;
}

void DriftCompensator::setCorrection(const DriftCorrection& correction) {
  std::lock_guard<std::mutex> lock(mutex_);
  correction_ = correction;
  injected_ = correction;
}

std::optional<FrameResult> DriftCompensator::takeResult() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<FrameResult> r = std::move(result_);
  result_.reset();
  return r;
}

CompensatorStats DriftCompensator::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void DriftCompensator::flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return (!pending_ && !busy_) || stop_; });
}

void DriftCompensator::run() {
  for (;;) {
    PendingFrame frame;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return pending_ || stop_; });
      if (stop_) return;
      frame = std::move(*pending_);
      pending_.reset();
      busy_ = true;
      if (injected_) {
        corrector_->setCorrection(*injected_);
        injected_.reset();
      }
    }
    idle_.notify_all();  // a waiting addFrame may hand in the next frame now

    const std::optional<Mat3> R_sensor = sensorOrientation(frame.tNs);
    std::optional<FrameResult> r;
    if (R_sensor) r = corrector_->processFrame(frame.tNs, frame.image, *R_sensor);

    {
      std::lock_guard<std::mutex> lock(mutex_);
      busy_ = false;
      ++stats_.framesProcessed;
      if (r) {
        stats_.updates += r->updated;
        // An injection that arrived during matching wins over this frame's result.
        if (!injected_) correction_ = corrector_->correction();
        result_ = std::move(r);
      }
    }
    idle_.notify_all();
  }
}

}  // namespace vantage
