#include "core/sensor/sensor_track.h"

#include <algorithm>

#include "core/math/timed_interpolation.h"

namespace vantage {

std::optional<Quat> sensorAt(const std::vector<SensorSample>& samples, int64_t tNs) {
  return slerpAtTime(
      samples, tNs, [](const SensorSample& s) { return s.R_ST; }, OutsideSpan::kHold);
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
