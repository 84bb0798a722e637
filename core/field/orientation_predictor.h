// The sensor's output predicted a little past its newest sample, for a pose asked for at
// the time it is drawn (continueTurn, core/sensor/sensor_extrapolation.h), over a stream
// that keeps only the last few samples.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include "core/sensor/sensor_extrapolation.h"
#include "core/sensor/source.h"

namespace vantage {

class OrientationPredictor {
 public:
  explicit OrientationPredictor(const PredictorOptions& options = {}) : options_(options) {}

  // Samples in increasing time; one not after the newest is ignored.
  void add(const SensorSample& sample);
  // R_ST at tNs >= the newest sample's time (earlier times get the newest sample: use an
  // interpolation of the history for those). nullopt before the first sample.
  std::optional<SensorPrediction> predict(int64_t tNs) const;
  std::optional<int64_t> newestTNs() const;

 private:
  PredictorOptions options_;
  std::deque<SensorSample> recent_;  // spanning a little more than rateBaselineNs
};

}  // namespace vantage
