// Live verification in the authoring tool: the site's landmarks tracked by a DriftCompensator
// (live mode, its own thread) on the frames the tool shows, with what the views draw (each
// landmark's predicted and matched position, the correction over time) and, when the source
// knows the truth, the registration error with and without the correction. Each sample is
// the frame's record as Replay (vantage-track) makes it (core/replay/replay_frame.h), so the
// two report the same errors at the same check points for the same frames.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "core/replay/check_points.h"
#include "core/replay/landmark_score_drift.h"
#include "core/runtime/drift_compensator.h"
#include "core/runtime/registration_error.h"
#include "core/site/site.h"

namespace vantage {

struct VerificationSample {
  int64_t tNs = 0;
  DriftCorrection correction;  // after the frame
  int used = 0;
  // With truth, the frame's check points (core/replay/check_points.h) and the errors at them;
  // the errors are empty without truth or when every grid point was excluded.
  int checkPoints = 0;
  std::optional<RegistrationError> uncorrected, corrected;
};

class LiveVerification {
 public:
  // Tracks the site's enabled landmarks with its calibration and matcher settings.
  explicit LiveVerification(const Site& site);
  ~LiveVerification();

  // The newest frame and the sensor samples since the previous call; never waits on the
  // matcher (a frame that arrives while it is busy replaces the waiting one). Add a frame's
  // sensor samples before the frame: its record measures the sensor orientation at tNs as
  // of addFrame, the one the matcher uses, however late poll() collects the result.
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
  // Every landmark's match scores so far (core/replay/landmark_score_drift.h).
  const LandmarkScoreLog& scoreLog() const { return scoreLog_; }
  int landmarkCount() const { return landmarks_; }
  // The matcher settings it tracks with (the site's when it started).
  const CompensatorOptions& options() const { return options_; }
  // Blocks until the matcher has processed every frame handed in (tests only).
  void flush();

  static constexpr size_t kHistory = 600;  // samples kept for the plots (20 s at 30 fps)

 private:
  CheckPoints checkPoints_;
  std::unique_ptr<DriftCompensator> compensator_;
  int landmarks_ = 0;
  CompensatorOptions options_;
  struct HandedIn {
    int64_t tNs;
    std::optional<Mat3> sensorR_VW, trueR_VW;
  };
  std::deque<HandedIn> frames_;  // the recent frames handed in, for their records
  std::optional<FrameResult> last_;
  std::deque<VerificationSample> history_;
  LandmarkScoreLog scoreLog_;
};

}  // namespace vantage
