#include "core/sim/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/sensor/sensor_calibration.h"
#include "core/sim/head_motion.h"

namespace vantage {
namespace {

constexpr int64_t kNsPerSec = 1000000000;

// Options with every error switched off.
SensorModelOptions perfectSensor() {
  SensorModelOptions o;
  o.latencyMs = 0;
  o.driftDegPerHour = 0;
  o.biasRandomWalkDegPerHourPerSqrtHour = 0;
  o.angleRandomWalkDegPerSqrtHour = 0;
  o.scaleFactor = 0;
  o.tiltErrorDeg = 0;
  o.noiseDeg = 0;
  return o;
}

OrientationTrajectory still(const Mat3& R_VW) {
  return [R_VW](int64_t) { return R_VW; };
}

OrientationTrajectory head(uint64_t seed, double durationSec) {
  auto motion = std::make_shared<HeadMotion>(HeadMotionOptions{}, seed, durationSec);
  return [motion](int64_t tNs) { return motion->R_VW(tNs); };
}

int64_t latencyNs(const SensorModelOptions& o) { return std::llround(o.latencyMs * 1e6); }

// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// Runs the sensor for durationSec and measures its azimuth drift the way the runtime sees it:
// calibrated from the first sample (paper 5.2, with the true thetaSV), the viewpoint
// azimuth from eq. (5) minus the true one. The expected scale-factor error, known from the
// true sensor azimuth turned since the start, is taken out. Returns deg/h.
// The error processes are defined in continuous time (their per-sample steps scale with the
// sample interval), so the runs sample at rateHz (10 Hz still, 25 Hz moving: the head turns
// at most 2.4 deg between samples) to stay fast under the sanitizers.
double measuredDriftDegPerHour(SensorModelOptions o, uint64_t seed,
                               const OrientationTrajectory& trueR_VW, double durationSec,
                               double rateHz) {
  o.rateHz = rateHz;
  SimulatedSensor sensor(o, seed, trueR_VW);
  const int64_t lag = latencyNs(o);
  const SensorSample first = sensor.next();
  const Mat3 trueFirst = trueR_VW(first.tNs - lag);
  const EulerZXY e0 = toEuler(trueFirst);
  EXPECT_LT(std::abs(e0.pitchDeg) + std::abs(e0.rollDeg), 1e-9) << "must start level";
  const double thetaSV = toEuler(sensor.R_VS().transpose()).azimuthDeg;
  const SensorCalibration c =
      SensorCalibration::fromAlignment(e0.azimuthDeg, toMatrix(first.R_ST), thetaSV);

  double trueSensorAzimuth = toEuler(sensor.trueR_ST(first.tNs - lag)).azimuthDeg;
  double turnedDeg = 0;  // true sensor azimuth since the start, unwrapped
  std::vector<double> hours, errors;
  const int64_t endNs = std::llround(durationSec * 1e9);
  for (;;) {
    const SensorSample s = sensor.next();
    if (s.tNs > endNs) break;
    const double a = toEuler(sensor.trueR_ST(s.tNs - lag)).azimuthDeg;
    turnedDeg += angleDiffDeg(a, trueSensorAzimuth);
    trueSensorAzimuth = a;
    const double measured = toEuler(c.viewFromSensor(toMatrix(s.R_ST))).azimuthDeg;
    const double truth = toEuler(trueR_VW(s.tNs - lag)).azimuthDeg;
    hours.push_back(static_cast<double>(s.tNs) / 3600e9);
    errors.push_back(angleDiffDeg(measured, truth) - o.scaleFactor * turnedDeg);
  }
  // The error grows by tens of degrees at most here, so unwrap it along the run.
  for (size_t i = 1; i < errors.size(); ++i)
    errors[i] = errors[i - 1] + angleDiffDeg(errors[i], errors[i - 1]);
  return slope(hours, errors);
}

TEST(SensorModel, ProfilesAreValidAndNamed) {
  for (const std::string& name : sensorProfileNames()) {
    const SensorModelOptions o = sensorProfile(name);
    EXPECT_EQ(o.check(), "") << name;
    EXPECT_EQ(o.profile, name);
  }
  const SensorModelOptions fog = sensorProfile("fog");
  EXPECT_DOUBLE_EQ(fog.rateHz, 250.0);
  EXPECT_DOUBLE_EQ(fog.latencyMs, 2.0);
  EXPECT_DOUBLE_EQ(fog.tiltErrorDeg, 0.5);
  EXPECT_DOUBLE_EQ(fog.scaleFactor, 0.001);
  EXPECT_NEAR(fog.driftDegPerHour, 5.0, 1e-12);  // 1 deg per 12 minutes
  const SensorModelOptions mems = sensorProfile("mems");
  EXPECT_GE(mems.driftDegPerHour, 10.0);
  EXPECT_GT(mems.biasRandomWalkDegPerHourPerSqrtHour, 0.0);
  EXPECT_DOUBLE_EQ(mems.tiltErrorDeg, 1.0);
  EXPECT_DOUBLE_EQ(mems.scaleFactor, 0.01);
  EXPECT_GE(mems.rateHz, 100.0);
  EXPECT_LE(mems.rateHz, 200.0);
  EXPECT_THROW(sensorProfile("laser"), std::invalid_argument);
}

TEST(SensorModel, CheckNamesTheBadParameter) {
  SensorModelOptions o;
  o.rateHz = 0;
  EXPECT_NE(o.check().find("rateHz"), std::string::npos);
  o = {};
  o.latencyMs = -1;
  EXPECT_NE(o.check().find("latencyMs"), std::string::npos);
  o = {};
  o.noiseDeg = std::nan("");
  EXPECT_NE(o.check().find("noiseDeg"), std::string::npos);
  o = {};
  o.mountSV = EulerZXY{0, 95, 0};
  EXPECT_NE(o.check().find("mountSV"), std::string::npos);
  o = {};
  o.scaleFactor = -1;
  EXPECT_NE(o.check().find("scaleFactor"), std::string::npos);
  EXPECT_THROW(SimulatedSensor(o, 1, still(Mat3::Identity())), std::invalid_argument);
}

TEST(SensorModel, JsonRoundTripsAndOverridesAProfile) {
  SensorModelOptions o = sensorProfile("mems");
  o.mountSV = EulerZXY{1, -2, 30};
  o.thetaTWDeg = 77.0;
  const nlohmann::json j = o;
  SensorModelOptions back;
  j.get_to(back);
  EXPECT_EQ(nlohmann::json(back), j);
  EXPECT_DOUBLE_EQ(back.mountSV->azimuthDeg, 30.0);
  EXPECT_DOUBLE_EQ(*back.thetaTWDeg, 77.0);

  SensorModelOptions fog = sensorProfile("fog");
  nlohmann::json{{"driftDegPerHour", -12.5}, {"mountSV", nullptr}}.get_to(fog);
  EXPECT_DOUBLE_EQ(fog.driftDegPerHour, -12.5);
  EXPECT_DOUBLE_EQ(fog.rateHz, 250.0);  // untouched keys keep the profile's values
  EXPECT_FALSE(fog.mountSV);

  EXPECT_THROW(nlohmann::json({{"driftDegPerHr", 1}}).get_to(fog), std::invalid_argument);
  EXPECT_THROW(nlohmann::json({{"rateHz", "fast"}}).get_to(fog), std::invalid_argument);
}

TEST(SensorModel, SamplesAreStampedAtTheRate) {
  SensorModelOptions o = sensorProfile("mems");
  o.rateHz = 150;  // a period that is not a whole number of ns
  SimulatedSensor sensor(o, 3, still(Mat3::Identity()));
  std::vector<SensorSample> samples;
  sensor.generateUntil(kNsPerSec, samples);
  ASSERT_EQ(samples.size(), 151u);  // k = 0 .. 150
  for (size_t k = 0; k < samples.size(); ++k)
    EXPECT_EQ(samples[k].tNs, std::llround(static_cast<double>(k) * 1e9 / 150.0));
  sensor.generateUntil(kNsPerSec, samples);  // nothing new
  EXPECT_EQ(samples.size(), 151u);
  EXPECT_GT(sensor.nextSampleTNs(), kNsPerSec);
}

TEST(SensorModel, PerfectSensorIsTheForwardModel) {
  SimulatedSensor sensor(perfectSensor(), 4, head(4, 40));
  for (int i = 0; i < 40 * 250; ++i) {
    const SensorSample s = sensor.next();
    ASSERT_LT(rotationAngleDeg(toMatrix(s.R_ST), sensor.trueR_ST(s.tNs)), 1e-9) << s.tNs;
  }
}

TEST(SensorModel, MountingIsDrawnNearAlignedUnlessGiven) {
  SensorModelOptions o;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    SimulatedSensor sensor(o, seed, still(Mat3::Identity()));
    const EulerZXY sv = toEuler(sensor.R_VS().transpose());
    EXPECT_LE(std::abs(sv.rollDeg), o.mountJitterDeg + 1e-9);
    EXPECT_LE(std::abs(sv.pitchDeg), o.mountJitterDeg + 1e-9);
    EXPECT_LE(std::abs(sv.azimuthDeg), o.mountJitterDeg + 1e-9);
    EXPECT_GT(sensor.thetaTWDeg(), -180.0);
    EXPECT_LE(sensor.thetaTWDeg(), 180.0);
  }
  EXPECT_NE(SimulatedSensor(o, 1, still(Mat3::Identity())).thetaTWDeg(),
            SimulatedSensor(o, 2, still(Mat3::Identity())).thetaTWDeg());
  o.mountSV = EulerZXY{2, -1, 40};
  o.thetaTWDeg = -120.0;
  SimulatedSensor given(o, 1, still(Mat3::Identity()));
  EXPECT_TRUE(given.R_VS().isApprox(fromEuler(2, -1, 40).transpose(), 1e-12));
  EXPECT_DOUBLE_EQ(given.thetaTWDeg(), -120.0);
}

TEST(SensorModel, DriftSlopeMatchesItsParameterStill) {
  const Mat3 level = Ry(30.0);
  const double fog = measuredDriftDegPerHour(sensorProfile("fog"), 5, still(level), 3600, 10);
  EXPECT_NEAR(fog, 5.0, 0.05 * 5.0);
  SensorModelOptions mems = sensorProfile("mems");
  mems.biasRandomWalkDegPerHourPerSqrtHour = 0;  // the pure bias; the walk is tested below
  const double memsSlope = measuredDriftDegPerHour(mems, 6, still(level), 3600, 10);
  EXPECT_NEAR(memsSlope, mems.driftDegPerHour, 0.05 * mems.driftDegPerHour);
  SensorModelOptions negative = sensorProfile("fog");
  negative.driftDegPerHour = -8.0;
  EXPECT_NEAR(measuredDriftDegPerHour(negative, 7, still(level), 3600, 10), -8.0, 0.05 * 8.0);
}

TEST(SensorModel, DriftSlopeMatchesItsParameterWhileLookingAround) {
  const double fog = measuredDriftDegPerHour(sensorProfile("fog"), 8, head(8, 3601), 3600, 25);
  EXPECT_NEAR(fog, 5.0, 0.05 * 5.0);
  SensorModelOptions mems = sensorProfile("mems");
  mems.biasRandomWalkDegPerHourPerSqrtHour = 0;
  const double memsSlope = measuredDriftDegPerHour(mems, 9, head(9, 3601), 3600, 25);
  EXPECT_NEAR(memsSlope, mems.driftDegPerHour, 0.05 * mems.driftDegPerHour);
}

TEST(SensorModel, BiasInstabilityMakesTheDriftWanderAroundItsParameter) {
  const SensorModelOptions mems = sensorProfile("mems");
  double sum = 0, minSlope = 1e9, maxSlope = -1e9;
  const int runs = 6;
  for (int seed = 0; seed < runs; ++seed) {
    const double s = measuredDriftDegPerHour(mems, 100 + seed, still(Ry(0)), 1800, 10);
    sum += s;
    minSlope = std::min(minSlope, s);
    maxSlope = std::max(maxSlope, s);
  }
  // 5 deg/h/sqrt(h) over half an hour moves the mean bias by about 2 deg/h.
  EXPECT_GT(maxSlope - minSlope, 0.5);
  EXPECT_NEAR(sum / runs, mems.driftDegPerHour, 0.2 * mems.driftDegPerHour);
}

TEST(SensorModel, ScaleFactorScalesTheTurnedAzimuthOverManyTurns) {
  SensorModelOptions o = perfectSensor();
  o.scaleFactor = 0.01;
  o.mountSV = EulerZXY{0, 0, 0};
  o.thetaTWDeg = 0.0;
  // Three and a half turns to the left in 70 s.
  const auto turning = [](int64_t tNs) { return Ry(18.0 * static_cast<double>(tNs) * 1e-9); };
  SimulatedSensor sensor(o, 1, turning);
  std::vector<SensorSample> samples;
  sensor.generateUntil(70 * kNsPerSec, samples);
  double reportedTurned = 0;
  for (size_t i = 1; i < samples.size(); ++i)
    reportedTurned += angleDiffDeg(toEuler(toMatrix(samples[i].R_ST)).azimuthDeg,
                                   toEuler(toMatrix(samples[i - 1].R_ST)).azimuthDeg);
  // R_ST = R_SV R_VW: the sensor turns with the camera (its azimuth grows with theirs).
  EXPECT_NEAR(reportedTurned, 1.01 * 1260.0, 1e-6);
}

TEST(SensorModel, TiltErrorsStayWithinTheirBoundAndVary) {
  for (const std::string& profile : sensorProfileNames()) {
    SensorModelOptions o = sensorProfile(profile);
    o.noiseDeg = 0;
    o.rateHz = 25;  // the tilt errors vary over minutes
    SimulatedSensor sensor(o, 10, head(10, 1201));
    const int64_t lag = latencyNs(o);
    double maxRoll = 0, maxPitch = 0;
    for (;;) {
      const SensorSample s = sensor.next();
      if (s.tNs > 1200 * kNsPerSec) break;
      const EulerZXY reported = toEuler(toMatrix(s.R_ST));
      const EulerZXY truth = toEuler(sensor.trueR_ST(s.tNs - lag));
      maxRoll = std::max(maxRoll, std::abs(angleDiffDeg(reported.rollDeg, truth.rollDeg)));
      maxPitch = std::max(maxPitch, std::abs(reported.pitchDeg - truth.pitchDeg));
    }
    EXPECT_LE(maxRoll, o.tiltErrorDeg + 1e-9) << profile;
    EXPECT_LE(maxPitch, o.tiltErrorDeg + 1e-9) << profile;
    EXPECT_GT(maxRoll, 0.3 * o.tiltErrorDeg) << profile;
    EXPECT_GT(maxPitch, 0.3 * o.tiltErrorDeg) << profile;
  }
}

TEST(SensorModel, ReportsTheOrientationDelayedByTheLatency) {
  SensorModelOptions o = perfectSensor();
  o.latencyMs = 12.0;
  const OrientationTrajectory trajectory = head(11, 31);
  SimulatedSensor sensor(o, 11, trajectory);
  double maxDelayedError = 0, maxUndelayedError = 0;
  // Also find the lag that fits best, by trying 0..20 ms.
  std::vector<double> lagError(21, 0.0);
  for (int i = 0; i < 30 * 250; ++i) {
    const SensorSample s = sensor.next();
    const Mat3 reported = toMatrix(s.R_ST);
    maxDelayedError =
        std::max(maxDelayedError, rotationAngleDeg(reported, sensor.trueR_ST(s.tNs - 12000000)));
    maxUndelayedError =
        std::max(maxUndelayedError, rotationAngleDeg(reported, sensor.trueR_ST(s.tNs)));
    if (i % 5 != 0) continue;
    for (int ms = 0; ms <= 20; ++ms)
      lagError[ms] += rotationAngleDeg(reported, sensor.trueR_ST(s.tNs - ms * 1000000));
  }
  EXPECT_LT(maxDelayedError, 1e-9);
  EXPECT_GT(maxUndelayedError, 0.1);  // the head turns at tens of deg/s
  EXPECT_EQ(std::min_element(lagError.begin(), lagError.end()) - lagError.begin(), 12);
}

TEST(SensorModel, SameSeedSameSamplesOtherSeedOthers) {
  const SensorModelOptions o = sensorProfile("mems");
  auto run = [&](uint64_t seed) {
    SimulatedSensor sensor(o, seed, head(1, 11));
    std::vector<SensorSample> samples;
    sensor.generateUntil(10 * kNsPerSec, samples);
    return samples;
  };
  const auto a = run(21), b = run(21), c = run(22);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  int differing = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].tNs, b[i].tNs);
    EXPECT_EQ(a[i].R_ST.coeffs(), b[i].R_ST.coeffs()) << i;
    differing += a[i].R_ST.coeffs() != c[i].R_ST.coeffs();
  }
  EXPECT_EQ(differing, static_cast<int>(a.size()));
}

TEST(SensorModel, WhiteNoiseHasItsSigma) {
  SensorModelOptions o = perfectSensor();
  o.noiseDeg = 0.05;
  o.mountSV = EulerZXY{0, 0, 0};
  o.thetaTWDeg = 0.0;
  SimulatedSensor sensor(o, 12, still(Ry(10.0)));
  double sumSq[3] = {0, 0, 0};
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const EulerZXY e = toEuler(toMatrix(sensor.next().R_ST));
    sumSq[0] += e.rollDeg * e.rollDeg;
    sumSq[1] += e.pitchDeg * e.pitchDeg;
    sumSq[2] += std::pow(angleDiffDeg(e.azimuthDeg, 10.0), 2);
  }
  for (double s : sumSq) EXPECT_NEAR(std::sqrt(s / n), 0.05, 0.05 * 0.05);
}

}  // namespace
}  // namespace vantage
