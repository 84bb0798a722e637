// Live verification in the authoring tool: the site's landmarks tracked by a DriftCompensator
// (live mode, its own thread) on the frames the tool shows, with what the views draw (each
// landmark's predicted and matched position, the correction over time) and, when the source
// knows the truth, the registration error with and without the correction.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "core/runtime/drift_compensator.h"
#include "core/runtime/registration_error.h"
#include "core/site/site.h"

namespace vantage {

struct VerificationSample {
  int64_t tNs = 0;
  DriftCorrection correction;  // after the frame
  int used = 0;
  std::optional<RegistrationError> uncorrected, corrected;  // with truth only
};

class LiveVerification {
 public:
  // Tracks the site's enabled landmarks with its calibration and matcher settings.
  explicit LiveVerification(const Site& site);
  ~LiveVerification();

  // The newest frame and the sensor samples since the previous call; never waits on the
  // matcher (a frame that arrives while it is busy replaces the waiting one).
  void addSensor(const std::vector<SensorSample>& samples);
  void addFrame(int64_t tNs, const cv::Mat& image, const std::optional<Mat3>& truthR_VW);
  // Collects the matcher's newest result; call once per UI frame.
  void poll();

  std::optional<Mat3> sensorOrientation(int64_t tNs) const;
  std::optional<Mat3> correctedOrientation(int64_t tNs) const;
  // Adds an offset to the current correction: the matcher then pulls it back.
  void injectDrift(double azimuthDeg, double pitchDeg = 0.0);
  DriftCorrection correction() const;
  const std::optional<FrameResult>& lastResult() const { return last_; }
  const std::deque<VerificationSample>& history() const { return history_; }
  CompensatorStats stats() const;
  int landmarkCount() const { return landmarks_; }
  // Blocks until the matcher has processed every frame handed in (tests only).
  void flush();

  static constexpr size_t kHistory = 600;  // samples kept for the plots (20 s at 30 fps)

 private:
  PinholeCamera camera_;
  std::unique_ptr<DriftCompensator> compensator_;
  int landmarks_ = 0;
  std::deque<std::pair<int64_t, Mat3>> truth_;  // truth of recent frames, for the results
  std::optional<FrameResult> last_;
  std::deque<VerificationSample> history_;
};

}  // namespace vantage
