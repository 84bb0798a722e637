// Whether a landmark's match score changes over a run: the mark of a landmark on something
// that moves or changes (a parked vehicle, a shadow's edge, a crane, foliage), which matches
// well while it stays and then less and less, or the other way round. A still landmark's
// score varies with the view by a few hundredths; its median over the first third of the
// run and over the last third agree. Export and `vantage-site validate --recording` warn
// about a landmark whose two medians differ by kWarnScoreChange or more.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/runtime/drift_corrector.h"
#include "core/site/site.h"
#include "core/site/site_warnings.h"

namespace vantage {

// A change of the median match score this large between the first and the last third of a
// landmark's matches is warned about.
inline constexpr double kWarnScoreChange = 0.15;
// Fewer matches than this, or matches over a shorter time, say nothing about a trend.
inline constexpr int kMinScoreSamples = 30;
inline constexpr double kMinScoreSpanSec = 5.0;

struct ScoreDrift {
  int id = 0;
  int samples = 0;
  double spanSec = 0.0;                      // from its first match to its last
  double earlyScore = 0.0, lateScore = 0.0;  // medians over the first and the last third
  double change() const { return lateScore - earlyScore; }
};

class LandmarkScoreLog {
 public:
  // Takes the similarity of every landmark matched on the frame (in view, searched). Only
  // frames whose correction was updated count: on the others the correction itself may be
  // off, and every landmark's score with it.
  void add(const FrameResult& frame);

  // Each landmark with at least kMinScoreSamples matches over kMinScoreSpanSec, by id.
  std::vector<ScoreDrift> drifts() const;
  bool empty() const { return scores_.empty(); }
  int64_t frames() const { return frames_; }  // updated frames taken so far
  void clear() { *this = LandmarkScoreLog(); }

  // Matches kept per landmark; past it every other one is dropped and the log keeps one
  // match in two from then on, so that a long run costs bounded memory.
  static constexpr size_t kMaxSamples = 1 << 14;

 private:
  struct Track {
    std::vector<float> tSec, score;
    int64_t stride = 1, seen = 0;
  };
  std::map<int, Track> scores_;
  int64_t firstTNs_ = 0, frames_ = 0;
  bool started_ = false;
};

// The warnings for a site's landmarks whose score changed by kWarnScoreChange or more over
// the run named `runName` ("the recording rec/", "this verification run").
std::vector<SiteWarning> scoreDriftWarnings(const Site& site, const LandmarkScoreLog& log,
                                            const std::string& runName);

}  // namespace vantage
