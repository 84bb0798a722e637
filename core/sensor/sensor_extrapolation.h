// The sensor's output continued a little past its newest sample: the body turns on at the
// angular rate of the last few samples: with D = R_ST(t) R_ST(t - s)^-1 the turn over the
// last s, R_ST(t + h) = D^(h/s) R_ST(t) (a constant rate about a fixed axis). A frame or a pose
// asked for after the newest sample (the sensor lags, or the frame came between two samples) gets
// this instead of the newest sample held, which at 60 deg/s and 4 ms between samples is 0.24 deg
// stale.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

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

// newest's R_ST continued to tNs (>= newest.tNs; earlier times get newest) at the rate of
// the turn from base to newest. base is older than newest; without a usable base (nullptr,
// or older than maxRateGapNs) the newest sample is held.
SensorPrediction continueTurn(const SensorSample* base, const SensorSample& newest, int64_t tNs,
                              const PredictorOptions& options = {});

// R_ST at tNs from a stream in increasing time: slerped between the samples either side,
// continued past the newest by continueTurn (its base the newest sample at least
// rateBaselineNs older), held before the first. nullopt when there are no samples.
std::optional<Quat> sensorAtOrAhead(const std::vector<SensorSample>& samples, int64_t tNs,
                                    const PredictorOptions& options = {});

}  // namespace vantage
