// The field runtime (docs/field-runtime.md): a site consumed live. Sensor samples and camera
// frames come in as they arrive, from any thread; the corrected orientation R_VW can be
// asked for at any time, predicted to it with the sensor's angular rate. Matching runs on
// the DriftCompensator's thread in live mode: a frame that arrives while it is busy replaces
// the one waiting, so nothing queues. Inputs are checked here, because an application
// behind the C interface is not trusted to: a refused sample or frame is counted, its reason
// kept, and a fault flag raised for a second; bad input never throws.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/field/field_faults.h"
#include "core/field/orientation_predictor.h"
#include "core/runtime/drift_compensator.h"
#include "core/site/site.h"

namespace vantage {

// A site the runtime cannot run (not calibrated, no landmark enabled...); what() names it.
class FieldRuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What became of an input handed to the runtime.
enum class FieldInput {
  kTaken,
  kInvalid,     // not finite, not a unit quaternion, not an 8-bit grey image
  kOutOfOrder,  // not after the previous sample (or frame)
  kWrongSize,   // a frame not of the site camera's size
};

struct FieldRuntimeOptions {
  std::optional<CompensatorOptions> compensator;  // overrides the site's matcher settings
  PredictorOptions prediction;
  // Inputs older than these (against the time status() is asked for) raise sensor_silent
  // and camera_silent.
  int64_t sensorTimeoutNs = 200'000'000;
  int64_t cameraTimeoutNs = 1'000'000'000;
  // A refused input keeps sensor_rejected or frame_refused up this long.
  int64_t faultHoldNs = 1'000'000'000;
  // A frame is matched only between two samples at most this far apart: the orientation at
  // its time is interpolated, never guessed across a sensor's silence.
  int64_t maxSampleGapNs = 100'000'000;
  // Frames waiting for the sensor sample after their time; beyond this the oldest goes.
  size_t maxWaitingFrames = 8;

  // Empty when valid, else what is wrong.
  std::string check() const;
};

// The corrected orientation at a time.
struct FieldPose {
  int64_t tNs = 0;                      // the time it is for
  Quat R_VW = Quat::Identity();         // world to camera (passive, docs/conventions.md), corrected
  Quat R_VW_sensor = Quat::Identity();  // the same from the sensor alone (eq. 5)
  int64_t sensorTNs = 0;                // the newest sensor sample it comes from
  int64_t predictedNs = 0;        // how far past that sample it was predicted (0: interpolated)
  bool predictionCapped = false;  // asked further past the newest sample than predicted
  double correctionDeg = 0.0;     // the angle between the corrected and sensor-only R_VW
  // The status a pose carries (FieldStatus's fields of the same names, as of tNs).
  int landmarksUsed = 0;
  std::optional<double> sinceUpdateSec;
  uint32_t faults = 0;
};

struct FieldStatus {
  int landmarksEnabled = 0;
  int landmarksVisible = 0;  // in the newest frame matched
  int landmarksUsed = 0;     // reliable and not outliers, in the newest frame matched
  bool reacquiring = false;  // the newest frame needed the wide search
  // From the newest frame whose matches updated the correction to the time asked; nullopt
  // before the first update.
  std::optional<double> sinceUpdateSec;
  DriftCorrection correction;
  double correctionDeg = 0.0;  // its size at the newest sample's orientation
  int64_t samples = 0, samplesRefused = 0;
  int64_t frames = 0;           // taken (of the right size, in time order)
  int64_t framesRefused = 0;    // wrong size or type, or not after the previous frame
  int64_t framesProcessed = 0;  // matched
  int64_t framesDropped = 0;    // replaced by a newer one before matching, or in a sensor gap
  int64_t updates = 0;
  std::optional<int64_t> newestSampleTNs, newestFrameTNs;
  uint32_t faults = 0;      // FieldFault bits
  std::string lastProblem;  // the newest reason an input was refused, "" when none
};

class FieldRuntime {
 public:
  // Throws FieldRuntimeError when the site cannot drive the runtime, or the options are
  // invalid. siteName names the site in messages.
  FieldRuntime(const Site& site, const std::string& siteName,
               const FieldRuntimeOptions& options = {});
  // loadSite(path) first: SiteFileError names the file and the JSON pointer.
  static std::unique_ptr<FieldRuntime> open(const std::string& sitePath,
                                            const FieldRuntimeOptions& options = {});
  ~FieldRuntime();
  FieldRuntime(const FieldRuntime&) = delete;
  FieldRuntime& operator=(const FieldRuntime&) = delete;

  // R_ST at its time, in increasing time. Refused (the reason in *why): a quaternion not
  // finite or not of unit norm within kSensorQuatNormTolerance (it is normalised), or a time
  // not after the newest sample's.
  FieldInput addSensorSample(const SensorSample& sample, std::string* why = nullptr);
  // A frame (CV_8UC1 of the site camera's size, copied) taken at tNs on the samples' clock.
  // It waits for the first sample at or after its time, so that matching starts from the
  // interpolated orientation rather than a stale one; once a sample covers it, the newest
  // covered frame goes to the matcher and older ones are dropped. Refused (the reason in
  // *why): a wrong size or type, or a time not after the previous frame's.
  FieldInput addFrame(int64_t tNs, const cv::Mat& image, std::string* why = nullptr);
  // An input refused before it got here (a malformed line, a sample stamped ahead of the
  // clock): counted as a refused sample and raising sensor_rejected.
  void noteRefusedSample(const std::string& why);

  // The corrected orientation at tNs: interpolated between samples up to the newest,
  // predicted past it (at most PredictorOptions::maxPredictionNs), with the status as of
  // tNs. nullopt before the first sample. Cheap: the pose loop calls it for every sample.
  std::optional<FieldPose> poseAt(int64_t tNs) const;
  // The state as of nowNs (the inputs' clock): counts, the newest match, fault flags.
  FieldStatus status(int64_t nowNs) const;
  // Waits until the frames handed to the matcher have been processed (offline use, tests).
  void flush();

  const Site& site() const { return site_; }
  const CompensatorOptions& compensatorOptions() const { return compensatorOptions_; }

 private:
  struct PendingFrame {
    int64_t tNs = 0;
    cv::Mat image;
  };
  void handWaitingLocked();
  bool bracketedLocked(int64_t tNs) const;
  void absorbResultsLocked() const;
  void refuseLocked(std::string why, int64_t& counter, std::optional<int64_t>& when);
  int64_t inputTimeLocked() const;
  uint32_t faultsLocked(int64_t nowNs) const;

  Site site_;
  std::string siteName_;
  FieldRuntimeOptions options_;
  CompensatorOptions compensatorOptions_;
  int landmarksEnabled_ = 0;
  std::unique_ptr<DriftCompensator> compensator_;

  mutable std::mutex mutex_;
  OrientationPredictor predictor_;
  std::deque<PendingFrame> waiting_;     // in time order
  std::deque<int64_t> recentSampleTNs_;  // the last second or two, for bracketedLocked
  std::optional<int64_t> newestSampleTNs_, newestFrameTNs_;
  int64_t samples_ = 0, samplesRefused_ = 0, frames_ = 0, framesRefused_ = 0;
  int64_t framesDropped_ = 0;  // replaced while waiting, or in a sensor's silence
  std::optional<int64_t> sampleRefusedAt_, frameRefusedAt_;  // on the inputs' clock
  std::string lastProblem_;
  // From the newest result taken from the compensator.
  mutable int landmarksVisible_ = 0, landmarksUsed_ = 0;
  mutable bool reacquiring_ = false;
  mutable std::optional<int64_t> lastUpdateTNs_;
};

}  // namespace vantage
