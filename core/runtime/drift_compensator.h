// DriftCompensator: the runtime API (paper 6.4). Sensor samples come in at sensor rate,
// frames at camera rate; matching runs on its own thread, and the corrected orientation
// can be asked for at any time without waiting on it.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "core/runtime/drift_corrector.h"
#include "core/sensor/sensor_calibration.h"
#include "core/sensor/source.h"

namespace vantage {

struct CompensatorStats {
  int64_t framesProcessed = 0;
  int64_t framesDropped = 0;  // replaced by a newer frame before matching reached them
  int64_t updates = 0;
};

class DriftCompensator {
 public:
  // dropFramesWhenBusy: live use keeps only the newest waiting frame; replay (false) makes
  // addFrame wait until the matcher has taken the previous one, so every frame counts.
  DriftCompensator(const CameraIntrinsics& camera, const SensorCalibration& calibration,
                   std::vector<Landmark> landmarks, const CompensatorOptions& options,
                   bool dropFramesWhenBusy = true);
  ~DriftCompensator();
  DriftCompensator(const DriftCompensator&) = delete;
  DriftCompensator& operator=(const DriftCompensator&) = delete;

  // Thread-safe and cheap; samples must come in time order (older ones are ignored).
  void addSensorSample(const SensorSample& sample);
  // Hands a frame (CV_8UC1, the camera's size) to the matching thread; the image is copied.
  void addFrame(int64_t tNs, const cv::Mat& image);

  // Eq. (5) at camera time tNs from the sensor alone: the sensor at tNs plus its latency
  // (calibration().sensorLatencyMs), slerped between samples, continued at the last rate
  // past the newest (core/sensor/sensor_extrapolation.h), held before the first. nullopt
  // before the first sample.
  std::optional<Mat3> sensorOrientation(int64_t tNs) const;
  // The same with the current drift correction applied.
  std::optional<Mat3> correctedOrientation(int64_t tNs) const;

  DriftCorrection correction() const;
  // Replaces the correction (e.g. the tool's "inject drift" control).
  void setCorrection(const DriftCorrection& correction);
  // The result of the newest processed frame not taken yet.
  std::optional<FrameResult> takeResult();
  CompensatorStats stats() const;
  // Waits until every frame handed in so far has been processed.
  void flush();

  const SensorCalibration& calibration() const { return calibration_; }

 private:
  struct PendingFrame {
    int64_t tNs;
    cv::Mat image;
  };
  void run();
  std::optional<Quat> sensorAt(int64_t tNs) const;

  SensorCalibration calibration_;
  bool dropFramesWhenBusy_;

  mutable std::mutex sensorMutex_;
  std::vector<SensorSample> samples_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  std::optional<PendingFrame> pending_;
  bool busy_ = false;
  bool stop_ = false;
  DriftCorrection correction_;
  std::optional<DriftCorrection> injected_;
  std::optional<FrameResult> result_;
  CompensatorStats stats_;

  std::unique_ptr<DriftCorrector> corrector_;  // touched by the worker thread only
  std::thread worker_;
};

}  // namespace vantage
