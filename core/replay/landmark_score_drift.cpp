#include "core/replay/landmark_score_drift.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vantage {

namespace {

double median(std::vector<float> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

}  // namespace

void LandmarkScoreLog::add(const FrameResult& frame) {
  if (!frame.updated) return;
  ++frames_;
  if (!started_) {
    firstTNs_ = frame.tNs;
    started_ = true;
  }
  const float tSec = static_cast<float>(1e-9 * static_cast<double>(frame.tNs - firstTNs_));
  for (const LandmarkObservation& o : frame.landmarks) {
    if (!o.visible || o.state == ObservationState::kOutOfView) continue;
    if (!std::isfinite(o.match.similarity)) continue;
    Track& t = scores_[o.id];
    if (t.seen++ % t.stride != 0) continue;
    t.tSec.push_back(tSec);
    t.score.push_back(static_cast<float>(o.match.similarity));
    if (t.tSec.size() >= kMaxSamples) {
      // Keep every other match and, from now on, one in two more.
      size_t kept = 0;
      for (size_t i = 0; i < t.tSec.size(); i += 2, ++kept) {
        t.tSec[kept] = t.tSec[i];
        t.score[kept] = t.score[i];
      }
      t.tSec.resize(kept);
      t.score.resize(kept);
      t.stride *= 2;
    }
  }
}

std::vector<ScoreDrift> LandmarkScoreLog::drifts() const {
  std::vector<ScoreDrift> out;
  for (const auto& [id, t] : scores_) {
    const size_t n = t.score.size();
    if (n < static_cast<size_t>(kMinScoreSamples)) continue;
    const double spanSec = t.tSec.back() - t.tSec.front();
    if (spanSec < kMinScoreSpanSec) continue;
    const auto third = static_cast<std::ptrdiff_t>(n / 3);
    ScoreDrift d;
    d.id = id;
    d.samples = static_cast<int>(n);
    d.spanSec = spanSec;
    d.earlyScore = median({t.score.begin(), t.score.begin() + third});
    d.lateScore = median({t.score.end() - third, t.score.end()});
    out.push_back(d);
  }
  return out;
}

std::vector<SiteWarning> scoreDriftWarnings(const Site& site, const LandmarkScoreLog& log,
                                            const std::string& runName) {
  std::vector<SiteWarning> out;
  for (const ScoreDrift& d : log.drifts()) {
    if (std::abs(d.change()) < kWarnScoreChange) continue;
    const auto lm = std::find_if(site.landmarks.begin(), site.landmarks.end(),
                                 [&](const Landmark& l) { return l.id == d.id; });
    if (lm == site.landmarks.end()) continue;
    char change[96];
    std::snprintf(change, sizeof change, " from %.2f to %.2f over %.0f s of ", d.earlyScore,
                  d.lateScore, d.spanSec);
    const std::string message =
        landmarkName(*lm) + ": its match score " + (d.change() < 0 ? "fell" : "rose") + change +
        runName +
        ": it may be on something that moves or changes (a vehicle, a shadow, foliage); "
        "recapture it on a still part of the view or disable it";
    out.push_back({"/landmarks/" + std::to_string(lm - site.landmarks.begin()), message});
  }
  return out;
}

}  // namespace vantage
