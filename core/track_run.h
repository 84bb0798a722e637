// A replay of the runtime over a source (docs/vantage-track.md): the DriftCompensator in
// replay mode (every frame processed) over a recording or the in-process simulator, with
// the sensor-only and corrected orientation of every frame and, where the source knows
// the truth, the registration error with and without correction at check points.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error_stats.h"
#include "core/registration_error.h"
#include "core/site.h"
#include "core/source.h"

namespace vantage {

// A site or source that cannot be tracked; what() is one line naming what and where.
class TrackError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Why the site cannot drive the runtime (not calibrated, no landmark enabled, invalid
// matcher options); empty when it can. siteName names it in the message.
std::string trackSiteProblem(const Site& site, const std::string& siteName);

// Empty when the two cameras are the same (size, focal lengths, principal point and
// distortion within 1e-6 px), else one line giving both: "camera mismatch: site
// 640x480 fx 670.1 ..., recording rec/ 320x240 fx 335.0 ...".
std::string cameraMismatch(const CameraIntrinsics& site, const std::string& siteName,
                           const CameraIntrinsics& source, const std::string& sourceName);

struct TrackRunOptions {
  // Overrides the site's tracker options (mode, score...) when set.
  std::optional<TrackerOptions> tracker;
  // Check points: a cols x rows grid across the view, less those within the template
  // half-size (N / 2 px, both axes) of a landmark in view in the true image.
  int checkCols = 8;
  int checkRows = 6;
  // Called after each frame's record is complete, with the number of frames done.
  std::function<void(int64_t framesDone)> onFrame;
};

struct TrackFrameRecord {
  int64_t frameIndex = 0;
  int64_t tNs = 0;
  bool hasSensor = false;  // false before the source's first sensor sample
  Mat3 sensorR_VW = Mat3::Identity();
  Mat3 correctedR_VW = Mat3::Identity();
  DriftCorrection correction;  // after this frame
  int visible = 0, reliable = 0, used = 0;
  bool updated = false;
  double costUs = 0.0;  // the correction step (DriftCorrector::processFrame); 0 without sensor
  // With truth (and sensor):
  bool hasTruth = false;
  Mat3 trueR_VW = Mat3::Identity();
  int checkPoints = 0;  // used for the errors below (0: every grid point was excluded)
  RegistrationError uncorrected, corrected;
  double uncorrectedAzimuthErrorDeg = 0.0;  // sensor-only minus true azimuth, wrapped
};

struct TrackErrorSummary {
  ErrorStats px, deg;       // of the per-frame mean over the check points (the paper's)
  double maxPointPx = 0.0;  // the largest error of any single check point
  double maxPointDeg = 0.0;
};

struct TrackSummary {
  int64_t frames = 0;
  int64_t updates = 0;
  int64_t framesWithTruth = 0;  // frames with an error measured
  int64_t framesWithLandmarkVisible = 0;
  std::optional<double> firstLandmarkVisibleS;  // time of the first frame with one in view
  ErrorStats costUs;                            // per processed frame
  TrackErrorSummary corrected, uncorrected;
  // Least-squares slope of the uncorrected azimuth error (unwrapped) against time.
  double uncorrectedDriftDegPerHour = 0.0;
  double wallS = 0.0;
  double framesPerS = 0.0;
};

class TrackRun {
 public:
  // Throws TrackError when trackSiteProblem(site) is not empty.
  TrackRun(Site site, std::string siteName, TrackRunOptions options = {});

  // Runs the compensator over the whole source (sourceName names it in messages). Throws
  // TrackError when the cameras differ or the source had no sensor sample at all, and
  // passes on the source's own errors (e.g. RecordingError).
  void run(Source& source, const std::string& sourceName);

  const Site& site() const { return site_; }
  const TrackerOptions& tracker() const { return tracker_; }
  int enabledLandmarks() const { return static_cast<int>(landmarks_.size()); }
  const std::vector<TrackFrameRecord>& records() const { return records_; }
  const TrackSummary& summary() const { return summary_; }

 private:
  Site site_;
  std::string siteName_;
  TrackRunOptions options_;
  TrackerOptions tracker_;
  std::vector<Landmark> landmarks_;  // the enabled ones
  std::vector<TrackFrameRecord> records_;
  TrackSummary summary_;
};

// The outputs (columns and keys in docs/vantage-track.md).
std::string orientationCsv(const std::vector<TrackFrameRecord>& records);
std::string errorsCsv(const std::vector<TrackFrameRecord>& records);
// summary.json's object; `extra` keys (site, recording, mode...) are added to it.
nlohmann::json summaryJson(const TrackRun& run, const nlohmann::json& extra);
// Registration error (px) against time (min), with and without correction; at most
// maxPoints points per line (each the mean of consecutive frames when there are more).
std::string errorSvg(const std::vector<TrackFrameRecord>& records, const std::string& title,
                     size_t maxPoints = 3000);

}  // namespace vantage
