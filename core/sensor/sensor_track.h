// Looking up a sensor stream at a time: interpolation between samples and the average
// over a short window (the calibration capture of paper 5.2 averages a few samples).
#pragma once

#include <optional>
#include <vector>

#include "core/sensor/source.h"

namespace vantage {

// R_ST at tNs, slerped between the samples either side; held at the ends. nullopt when
// there are no samples. samples must be in increasing time.
std::optional<Quat> sensorAt(const std::vector<SensorSample>& samples, int64_t tNs);

struct SensorAverage {
  Mat3 R_ST = Mat3::Identity();
  int count = 0;
  double spreadDeg = 0.0;  // largest angle of a sample from the average
};

// The average of the samples with t in [t0Ns, t1Ns]; count 0 when there are none.
SensorAverage averageSensor(const std::vector<SensorSample>& samples, int64_t t0Ns, int64_t t1Ns);

}  // namespace vantage
