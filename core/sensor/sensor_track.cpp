#include "core/sensor/sensor_track.h"

#include <algorithm>

namespace vantage {

std::optional<Quat> sensorAt(const std::vector<SensorSample>& samples, int64_t tNs) {
  if (samples.empty()) return std::nullopt;
  if (tNs <= samples.front().tNs) return samples.front().R_ST;
  if (tNs >= samples.back().tNs) return samples.back().R_ST;
  const auto after = std::lower_bound(samples.begin(), samples.end(), tNs,
                                      [](const SensorSample& s, int64_t t) { return s.tNs < t; });
  const auto before = after - 1;
  const double a =
      static_cast<double>(tNs - before->tNs) / static_cast<double>(after->tNs - before->tNs);
  return before->R_ST.slerp(a, after->R_ST);
}

SensorAverage averageSensor(const std::vector<SensorSample>& samples, int64_t t0Ns, int64_t t1Ns) {
  SensorAverage avg;
  std::vector<Mat3> window;
  for (const SensorSample& s : samples)
    if (s.tNs >= t0Ns && s.tNs <= t1Ns) window.push_back(toMatrix(s.R_ST));
  avg.count = static_cast<int>(window.size());
  if (window.empty()) return avg;
  avg.R_ST = averageRotations(window);
  for (const Mat3& R : window)
    avg.spreadDeg = std::max(avg.spreadDeg, rotationAngleDeg(R, avg.R_ST));
  return avg;
}

}  // namespace vantage
