#include "core/field/orientation_predictor.h"

#include <algorithm>

#include "core/math/rotation.h"

namespace vantage {

void OrientationPredictor::add(const SensorSample& sample) {
  if (!recent_.empty() && sample.tNs <= recent_.back().tNs) return;
  recent_.push_back(sample);
  // Keep one sample at least rateBaselineNs older than the newest, and nothing older.
  while (recent_.size() > 2 && recent_.back().tNs - recent_[1].tNs >= options_.rateBaselineNs)
    recent_.pop_front();
}

std::optional<int64_t> OrientationPredictor::newestTNs() const {
  if (recent_.empty()) return std::nullopt;
  return recent_.back().tNs;
}

std::optional<SensorPrediction> OrientationPredictor::predict(int64_t tNs) const {
  if (recent_.empty()) return std::nullopt;
  const SensorSample& newest = recent_.back();
  SensorPrediction p;
  p.R_ST = newest.R_ST;
  p.newestTNs = newest.tNs;
  const int64_t ahead = std::max<int64_t>(0, tNs - newest.tNs);
  p.capped = ahead > options_.maxPredictionNs;
  p.aheadNs = std::min(ahead, options_.maxPredictionNs);
  if (recent_.size() < 2) return p;
  const SensorSample& base = recent_.front();
  const int64_t spanNs = newest.tNs - base.tNs;
  if (spanNs <= 0 || spanNs > options_.maxRateGapNs) return p;
  // D = R_new R_base^T, the turn between the two samples as seen in S.
  const Eigen::AngleAxisd turn(newest.R_ST * base.R_ST.conjugate());
  const double radPerNs = turn.angle() / static_cast<double>(spanNs);
  p.rateDegPerSec = radToDeg(radPerNs * 1e9);
  if (p.aheadNs == 0 || turn.angle() == 0.0) return p;
  const Eigen::AngleAxisd onward(radPerNs * static_cast<double>(p.aheadNs), turn.axis());
  p.R_ST = (Quat(onward) * newest.R_ST).normalized();
  return p;
}

}  // namespace vantage
