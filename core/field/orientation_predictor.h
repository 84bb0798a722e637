// The sensor's output predicted a little past its newest sample, for a pose asked for at
// the time it is drawn: the body turns on at the angular rate of the last few samples
// (constant rate about S's axes, R_ST(t + h) = Exp(-w h) R_ST(t), the passive form of the
// gyro integration in docs/recording-format.md).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include "core/sensor/source.h"

namespace vantage {

struct PredictorOptions {
  // The rate is measured between the newest sample and the one this much older: long enough
  // that sensor noise hardly moves it, short enough to follow the head.
  int64_t rateBaselineNs = 20'000'000;
  // Predictions go at most this far past the newest sample, then hold: a pose is never
  // extrapolated into a sensor's silence.
  int64_t maxPredictionNs = 100'000'000;
  // Samples further apart than this give no rate (after a gap the head may have stopped).
  int64_t maxRateGapNs = 250'000'000;
};

struct SensorPrediction {
  Quat R_ST = Quat::Identity();
  int64_t newestTNs = 0;  // the sample it was predicted from
  int64_t aheadNs = 0;    // how far past it (after the cap)
  bool capped = false;    // asked further ahead than maxPredictionNs
  double rateDegPerSec = 0.0;
};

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
