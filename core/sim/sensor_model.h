// Error model of a simulated gyro-based orientation sensor (docs/simulator.md). The sensor
// outputs R_ST, its body S in its reference frame T (docs/conventions.md); the true output
// comes from the forward model sensorReading(R_VS, thetaTW, R_VW) of the true camera
// orientation, and the errors are applied to its Z-X-Y Euler angles:
//   roll'    = roll + eRoll(t) + noise
//   pitch'   = pitch + ePitch(t) + noise
//   azimuth' = azimuth0 + (1 + scaleFactor) (azimuth(t) - azimuth0) + drift(t) + noise
// with the true azimuth unwrapped (continuous over many turns) and everything evaluated at
// t - latency: the sample stamped t reports the orientation of the past.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/math/rotation.h"
#include "core/sensor/source.h"
#include "core/sim/sim_random.h"

namespace vantage {

struct SensorModelOptions {
  std::string profile = "fog";  // the profile these values started from (informational)
  double rateHz = 250.0;        // output rate
  double latencyMs = 2.0;       // the sample stamped t reports the orientation at t - latency

  // Azimuth (rotation about gravity): what the accelerometers cannot hold.
  double driftDegPerHour = 5.0;  // constant rate bias, signed: reported minus true azimuth
  // Bias instability: the rate bias performs a random walk of this strength.
  double biasRandomWalkDegPerHourPerSqrtHour = 0.0;
  double angleRandomWalkDegPerSqrtHour = 0.02;  // white rate noise, integrated
  double scaleFactor = 0.001;                   // relative azimuth scale error (0.001 = 0.1%)

  // Pitch and roll (held to gravity): a slowly varying error bounded by tiltErrorDeg, a sum
  // of three sinusoids with periods around tiltErrorPeriodSec, independent per axis.
  double tiltErrorDeg = 0.5;
  double tiltErrorPeriodSec = 120.0;

  double noiseDeg = 0.003;  // white noise (sigma) on each reported angle

  // The true mounting: R_SV = R_VS^T as Z-X-Y Euler angles. When not given, each angle is
  // drawn uniformly within +-mountJitterDeg of a sensor aligned with the camera.
  std::optional<EulerZXY> mountSV;
  double mountJitterDeg = 3.0;
  // The true azimuth of the sensor's reference frame; uniform in (-180, 180] when not given.
  std::optional<double> thetaTWDeg;

  // Empty when valid, else what is wrong ("rateHz must be positive and finite, got 0").
  std::string check() const;
};

// Named profiles: "fog" (the paper's TISS-5-40 fiber optic gyro) and "mems" (a consumer
// MEMS IMU). Throws std::invalid_argument naming the profile for any other name.
SensorModelOptions sensorProfile(const std::string& name);
// The profile names, in the order above.
std::vector<std::string> sensorProfileNames();

// JSON with one key per field, units in the names (meta.json's simulation.sensorModel).
// from_json updates only the keys present, so an object can override a profile; an unknown
// key or a wrong type throws std::invalid_argument naming the key.
void to_json(nlohmann::json& j, const SensorModelOptions& o);
void from_json(const nlohmann::json& j, SensorModelOptions& o);

// The true camera orientation R_VW over time (t in ns, may be negative).
using OrientationTrajectory = std::function<Mat3(int64_t tNs)>;

// A mounted sensor with the error model above, producing its samples in time order for a
// true trajectory. Deterministic given the options, the seed and the trajectory. Sample k
// is stamped round(k * 1e9 / rateHz) ns, from k = 0.
class SimulatedSensor {
 public:
  // options.check() must be empty (throws std::invalid_argument otherwise).
  SimulatedSensor(const SensorModelOptions& options, uint64_t seed, OrientationTrajectory trueR_VW);

  const SensorModelOptions& options() const { return options_; }
  // The true mounting and reference azimuth (drawn from the seed unless the options give them).
  const Mat3& R_VS() const { return R_VS_; }
  double thetaTWDeg() const { return thetaTWDeg_; }

  // Time stamp of the next sample next() will produce.
  int64_t nextSampleTNs() const;
  // The next sample.
  SensorSample next();
  // Appends every sample stamped at or before tNs that was not produced yet, ascending.
  void generateUntil(int64_t tNs, std::vector<SensorSample>& out);

  // The error-free output at time t (no latency): the forward model of the true orientation.
  Mat3 trueR_ST(int64_t tNs) const;

 private:
  struct Tilt {  // sum of three sinusoids, bounded by the sum of the amplitudes
    double amplitudeDeg[3];
    double omegaRadPerSec[3];
    double phaseRad[3];
    double at(double tS) const;
  };

  SensorModelOptions options_;
  OrientationTrajectory trueR_VW_;
  SimRandom random_;
  Mat3 R_VS_;
  double thetaTWDeg_ = 0.0;
  Tilt roll_{}, pitch_{};

  int64_t index_ = 0;            // of the next sample
  double startTrueTS_ = 0.0;     // time (s, latency applied) of the first sample
  double lastTrueTS_ = 0.0;      // and of the previous one
  double azimuth0Deg_ = 0.0;     // true azimuth of the first sample
  double azimuthUnwrapped_ = 0;  // true azimuth, continuous
  double azimuthWrapped_ = 0;    // true azimuth of the previous sample, (-180, 180]
  double biasDegPerS_ = 0.0;     // current rate bias
  double driftDeg_ = 0.0;        // integrated bias walk and angle random walk
};

}  // namespace vantage
