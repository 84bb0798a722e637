#include "core/field/orientation_predictor.h"

#include <algorithm>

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
  return continueTurn(recent_.size() < 2 ? nullptr : &recent_.front(), recent_.back(), tNs,
                      options_);
}

}  // namespace vantage
