#include "core/sensor/sensor_extrapolation.h"

#include <algorithm>

#include "core/sensor/sensor_track.h"

namespace vantage {

SensorPrediction continueTurn(const SensorSample* base, const SensorSample& newest, int64_t tNs,
                              const PredictorOptions& options) {
  SensorPrediction p;
  p.R_ST = newest.R_ST;
  p.newestTNs = newest.tNs;
  const int64_t ahead = std::max<int64_t>(0, tNs - newest.tNs);
  p.capped = ahead > options.maxPredictionNs;
  p.aheadNs = std::min(ahead, options.maxPredictionNs);
  if (!base) return p;
  const int64_t spanNs = newest.tNs - base->tNs;
  if (spanNs <= 0 || spanNs > options.maxRateGapNs) return p;
  // D = R_new R_base^T, the turn between the two samples as seen in S.
  const Eigen::AngleAxisd turn(newest.R_ST * base->R_ST.conjugate());
  const double radPerNs = turn.angle() / static_cast<double>(spanNs);
  p.rateDegPerSec = radToDeg(radPerNs * 1e9);
  if (p.aheadNs == 0 || turn.angle() == 0.0) return p;
  const Eigen::AngleAxisd onward(radPerNs * static_cast<double>(p.aheadNs), turn.axis());
  p.R_ST = (Quat(onward) * newest.R_ST).normalized();
  return p;
}

std::optional<Quat> sensorAtOrAhead(const std::vector<SensorSample>& samples, int64_t tNs,
                                    const PredictorOptions& options) {
  if (samples.empty()) return std::nullopt;
  const SensorSample& newest = samples.back();
  if (tNs <= newest.tNs) return sensorAt(samples, tNs);
  // The newest sample at least rateBaselineNs older than the newest one.
  const auto firstTooNew =
      std::upper_bound(samples.begin(), samples.end(), newest.tNs - options.rateBaselineNs,
                       [](int64_t t, const SensorSample& s) { return t < s.tNs; });
  const SensorSample* base = firstTooNew == samples.begin() ? nullptr : &*(firstTooNew - 1);
  if (!base && samples.size() >= 2) base = &samples.front();
  return continueTurn(base, newest, tNs, options).R_ST;
}

}  // namespace vantage
