// A replay of the runtime over a source (docs/vantage-track.md): the DriftCompensator in
// replay mode (every frame processed) over a recording or the in-process simulator, with
// the sensor-only and corrected orientation of every frame and, where the source knows
// the truth, the registration error with and without correction at check points.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/math/error_stats.h"
#include "core/replay/check_points.h"
#include "core/replay/landmark_score_drift.h"
#include "core/replay/replay_frame.h"
#include "core/runtime/registration_error.h"
#include "core/sensor/source.h"
#include "core/site/site.h"
#include "core/site/site_readiness.h"

namespace vantage {

// A site or source that cannot be tracked; what() is one line naming what and where.
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Empty when the two cameras are the same (size, focal lengths, principal point and
// distortion within 1e-6 px), else one line giving both: "camera mismatch: site
// 640x480 fx 670.1 ..., recording rec/ 320x240 fx 335.0 ...".
std::string cameraMismatch(const CameraIntrinsics& site, const std::string& siteName,
                           const CameraIntrinsics& source, const std::string& sourceName);

struct ReplayOptions {
  // Overrides the site's compensator options (mode, score...) when set.
  std::optional<CompensatorOptions> compensator;
  // Check points (core/replay/check_points.h): a cols x rows grid across the view, less
  // those within the template half-size (N / 2 px, both axes) of a landmark in view in the
  // true image.
  int checkCols = kCheckCols;
  int checkRows = kCheckRows;
  // Called after each frame's record is complete, with the number of frames done.
  std::function<void(int64_t framesDone)> onFrame;
};

struct ReplayErrorSummary {
  ErrorStats px, deg;       // of the per-frame mean over the check points (the paper's)
  double maxPointPx = 0.0;  // the largest error of any single check point
  double maxPointDeg = 0.0;
};

struct ReplaySummary {
  int64_t frames = 0;
  int64_t updates = 0;
  int64_t framesWithTruth = 0;  // frames with an error measured
  int64_t framesWithLandmarkVisible = 0;
  std::optional<double> firstLandmarkVisibleSec;  // time of the first frame with one in view
  ErrorStats costUs;                              // per processed frame
  ReplayErrorSummary corrected, uncorrected;
  // Least-squares slope of the uncorrected azimuth error (unwrapped) against time.
  double uncorrectedDriftDegPerHour = 0.0;
  double wallSec = 0.0;
  double framesPerSec = 0.0;
};

class Replay {
 public:
  // Throws ReplayError when siteRuntimeProblem(site) is not empty.
  Replay(Site site, std::string siteName, ReplayOptions options = {});

  // Runs the compensator over the whole source (sourceName names it in messages). Throws
  // ReplayError when the cameras differ or the source had no sensor sample at all, and
  // passes on the source's own errors (e.g. RecordingError).
  void run(Source& source, const std::string& sourceName);

  const Site& site() const { return site_; }
  const CompensatorOptions& compensatorOptions() const { return compensatorOptions_; }
  int enabledLandmarks() const { return static_cast<int>(landmarks_.size()); }
  const std::vector<ReplayFrame>& records() const { return records_; }
  const ReplaySummary& summary() const { return summary_; }
  // Every landmark's match scores over the run, for scoreDriftWarnings.
  const LandmarkScoreLog& scoreLog() const { return scoreLog_; }

 private:
  Site site_;
  std::string siteName_;
  ReplayOptions options_;
  CompensatorOptions compensatorOptions_;
  std::vector<Landmark> landmarks_;  // the enabled ones
  std::vector<ReplayFrame> records_;
  ReplaySummary summary_;
  LandmarkScoreLog scoreLog_;
};

// The outputs (columns and keys in docs/vantage-track.md).
std::string orientationCsv(const std::vector<ReplayFrame>& records);
std::string errorsCsv(const std::vector<ReplayFrame>& records);
// summary.json's object; `extra` keys (site, recording, mode...) are added to it.
nlohmann::json summaryJson(const Replay& run, const nlohmann::json& extra);
// Registration error (px) against time (min), with and without correction; at most
// maxPoints points per line (each the mean of consecutive frames when there are more).
std::string errorSvg(const std::vector<ReplayFrame>& records, const std::string& title,
                     size_t maxPoints = 3000);

}  // namespace vantage
