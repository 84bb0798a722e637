#include "core/sim/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/sensor/sensor_calibration.h"

namespace vantage {

namespace {

using DoubleField = std::pair<const char*, double SensorModelOptions::*>;

// Every plain number of the options, by its JSON key.
const std::vector<DoubleField>& doubleFields() {
  static const std::vector<DoubleField> fields = {
      {"rateHz", &SensorModelOptions::rateHz},
      {"latencyMs", &SensorModelOptions::latencyMs},
      {"driftDegPerHour", &SensorModelOptions::driftDegPerHour},
      {"biasRandomWalkDegPerHourPerSqrtHour",
       &SensorModelOptions::biasRandomWalkDegPerHourPerSqrtHour},
      {"angleRandomWalkDegPerSqrtHour", &SensorModelOptions::angleRandomWalkDegPerSqrtHour},
      {"scaleFactor", &SensorModelOptions::scaleFactor},
      {"tiltErrorDeg", &SensorModelOptions::tiltErrorDeg},
      {"tiltErrorPeriodSec", &SensorModelOptions::tiltErrorPeriodSec},
      {"noiseDeg", &SensorModelOptions::noiseDeg},
      {"mountJitterDeg", &SensorModelOptions::mountJitterDeg},
  };
  return fields;
}

bool finite(double v) { return std::isfinite(v); }

double number(const nlohmann::json& v, const std::string& key) {
  if (!v.is_number())
    throw std::invalid_argument("sensor model: " + key + ": expected a number, got " + v.dump());
  return v.get<double>();
}

}  // namespace

std::string SensorModelOptions::check() const {
  std::ostringstream err;
  auto atLeast0 = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!finite(rateHz) || rateHz <= 0 || rateHz > 100000)
    err << "rateHz must be in (0, 100000], got " << rateHz;
  else if (!atLeast0(latencyMs) || latencyMs > 10000)
    err << "latencyMs must be in [0, 10000], got " << latencyMs;
  else if (!finite(driftDegPerHour))
    err << "driftDegPerHour must be finite, got " << driftDegPerHour;
  else if (!atLeast0(biasRandomWalkDegPerHourPerSqrtHour))
    err << "biasRandomWalkDegPerHourPerSqrtHour must be >= 0, got "
        << biasRandomWalkDegPerHourPerSqrtHour;
  else if (!atLeast0(angleRandomWalkDegPerSqrtHour))
    err << "angleRandomWalkDegPerSqrtHour must be >= 0, got " << angleRandomWalkDegPerSqrtHour;
  else if (!finite(scaleFactor) || std::abs(scaleFactor) >= 0.5)
    err << "scaleFactor must be in (-0.5, 0.5), got " << scaleFactor;
  else if (!atLeast0(tiltErrorDeg) || tiltErrorDeg > 30)
    err << "tiltErrorDeg must be in [0, 30], got " << tiltErrorDeg;
  else if (!finite(tiltErrorPeriodSec) || tiltErrorPeriodSec <= 0)
    err << "tiltErrorPeriodSec must be positive, got " << tiltErrorPeriodSec;
  else if (!atLeast0(noiseDeg) || noiseDeg > 10)
    err << "noiseDeg must be in [0, 10], got " << noiseDeg;
  else if (!atLeast0(mountJitterDeg) || mountJitterDeg > 45)
    err << "mountJitterDeg must be in [0, 45], got " << mountJitterDeg;
  else if (mountSV && (!finite(mountSV->rollDeg) || !finite(mountSV->azimuthDeg) ||
                       !finite(mountSV->pitchDeg) || std::abs(mountSV->pitchDeg) > 90))
    err << "mountSV must be finite with pitch in [-90, 90]";
  else if (thetaTWDeg && !finite(*thetaTWDeg))
    err << "thetaTWDeg must be finite, got " << *thetaTWDeg;
  return err.str();
}

SensorModelOptions sensorProfile(const std::string& name) {
  SensorModelOptions o;  // the defaults are the fog profile
  if (name == "fog") return o;
  if (name == "mems") {
    o.profile = "mems";
    o.rateHz = 200.0;
    o.latencyMs = 10.0;
    o.driftDegPerHour = 30.0;
    o.biasRandomWalkDegPerHourPerSqrtHour = 5.0;
    o.angleRandomWalkDegPerSqrtHour = 0.3;
    o.scaleFactor = 0.01;
    o.tiltErrorDeg = 1.0;
    o.tiltErrorPeriodSec = 60.0;
    o.noiseDeg = 0.05;
    return o;
  }
  throw std::invalid_argument("unknown sensor profile '" + name + "' (expected fog or mems)");
}

std::vector<std::string> sensorProfileNames() { return {"fog", "mems"}; }

void to_json(nlohmann::json& j, const SensorModelOptions& o) {
  j = nlohmann::json::object();
  j["profile"] = o.profile;
  for (const auto& [key, field] : doubleFields()) j[key] = o.*field;
  if (o.mountSV)
    j["mountSV"] = {{"rollDeg", o.mountSV->rollDeg},
                    {"pitchDeg", o.mountSV->pitchDeg},
                    {"azimuthDeg", o.mountSV->azimuthDeg}};
  else
    j["mountSV"] = nullptr;
  j["thetaTWDeg"] = o.thetaTWDeg ? nlohmann::json(*o.thetaTWDeg) : nlohmann::json(nullptr);
}

void from_json(const nlohmann::json& j, SensorModelOptions& o) {
  if (!j.is_object()) throw std::invalid_argument("sensor model: expected an object");
  for (const auto& [key, value] : j.items()) {
    const auto& fields = doubleFields();
    const auto it = std::find_if(fields.begin(), fields.end(),
                                 [&name = key](const DoubleField& f) { return name == f.first; });
    if (it != fields.end()) {
      o.*(it->second) = number(value, key);
    } else if (key == "profile") {
      if (!value.is_string())
        throw std::invalid_argument("sensor model: profile: expected a string");
      o.profile = value.get<std::string>();
    } else if (key == "mountSV") {
      if (value.is_null()) {
        o.mountSV.reset();
        continue;
      }
      if (!value.is_object())
        throw std::invalid_argument("sensor model: mountSV: expected null or an object");
      EulerZXY e;
      for (const auto& [k, v] : value.items()) {
        if (k == "rollDeg")
          e.rollDeg = number(v, "mountSV.rollDeg");
        else if (k == "pitchDeg")
          e.pitchDeg = number(v, "mountSV.pitchDeg");
        else if (k == "azimuthDeg")
          e.azimuthDeg = number(v, "mountSV.azimuthDeg");
        else
          throw std::invalid_argument("sensor model: mountSV: unknown key '" + k + "'");
      }
      o.mountSV = e;
    } else if (key == "thetaTWDeg") {
      if (value.is_null())
        o.thetaTWDeg.reset();
      else
        o.thetaTWDeg = number(value, key);
    } else {
      throw std::invalid_argument("sensor model: unknown parameter '" + key + "'");
    }
  }
}

double SimulatedSensor::Tilt::at(double tS) const {
  double e = 0;
  for (int k = 0; k < 3; ++k) e += amplitudeDeg[k] * std::sin(omegaRadPerSec[k] * tS + phaseRad[k]);
  return e;
}

SimulatedSensor::SimulatedSensor(const SensorModelOptions& options, uint64_t seed,
                                 OrientationTrajectory trueR_VW)
    : options_(options), trueR_VW_(std::move(trueR_VW)), random_(deriveSeed(seed, 0)) {
  if (const std::string err = options_.check(); !err.empty())
    throw std::invalid_argument("sensor model: " + err);
  // The mounting and the error processes draw from their own streams, so that e.g. giving
  // the mounting does not change the noise of the same seed.
  SimRandom mount(deriveSeed(seed, 1));
  const double j = options_.mountJitterDeg;
  const EulerZXY drawnSV{mount.uniform(-j, j), mount.uniform(-j, j), mount.uniform(-j, j)};
  const double drawnTW = wrapDeg(mount.uniform(-180.0, 180.0));
  R_VS_ = fromEuler(options_.mountSV.value_or(drawnSV)).transpose();
  thetaTWDeg_ = options_.thetaTWDeg.value_or(drawnTW);

  SimRandom tilt(deriveSeed(seed, 2));
  static constexpr double kShare[3] = {0.5, 0.3, 0.2};  // amplitudes sum to the bound
  for (Tilt* axis : {&roll_, &pitch_}) {
    for (int k = 0; k < 3; ++k) {
      axis->amplitudeDeg[k] = kShare[k] * options_.tiltErrorDeg;
      const double periodSec = options_.tiltErrorPeriodSec * tilt.uniform(0.5, 2.0);
      axis->omegaRadPerSec[k] = 2.0 * kPi / periodSec;
      axis->phaseRad[k] = tilt.uniform(0.0, 2.0 * kPi);
    }
  }
}

int64_t SimulatedSensor::nextSampleTNs() const {
  return std::llround(static_cast<double>(index_) * 1e9 / options_.rateHz);
}

Mat3 SimulatedSensor::trueR_ST(int64_t tNs) const {
  return sensorReading(R_VS_, thetaTWDeg_, trueR_VW_(tNs));
}

SensorSample SimulatedSensor::next() {
  const int64_t tNs = nextSampleTNs();
  const int64_t trueTNs = tNs - std::llround(options_.latencyMs * 1e6);
  const double trueTS = static_cast<double>(trueTNs) * 1e-9;
  const EulerZXY e = toEuler(trueR_ST(trueTNs));

  if (index_ == 0) {
    startTrueTS_ = trueTS;
    azimuth0Deg_ = azimuthUnwrapped_ = azimuthWrapped_ = e.azimuthDeg;
  } else {
    azimuthUnwrapped_ += angleDiffDeg(e.azimuthDeg, azimuthWrapped_);
    azimuthWrapped_ = e.azimuthDeg;
    // Stochastic parts of the drift, integrated over the sample interval.
    const double dtSec = trueTS - lastTrueTS_;
    const double arwDegPerSqrtSec = options_.angleRandomWalkDegPerSqrtHour / 60.0;
    // deg/h per sqrt(h) = (deg/s) / 3600 per (sqrt(s) / 60).
    const double biasWalkDegPerSecPerSqrtSec =
        options_.biasRandomWalkDegPerHourPerSqrtHour / (3600.0 * 60.0);
    driftDeg_ += biasDegPerS_ * dtSec + random_.normal(arwDegPerSqrtSec * std::sqrt(dtSec));
    biasDegPerS_ += random_.normal(biasWalkDegPerSecPerSqrtSec * std::sqrt(dtSec));
  }
  lastTrueTS_ = trueTS;

  const double drift = options_.driftDegPerHour * (trueTS - startTrueTS_) / 3600.0 + driftDeg_;
  const double sigma = options_.noiseDeg;
  const double roll = e.rollDeg + roll_.at(trueTS) + random_.normal(sigma);
  const double pitch =
      std::clamp(e.pitchDeg + pitch_.at(trueTS) + random_.normal(sigma), -90.0, 90.0);
  const double azimuth = azimuth0Deg_ +
                         (1.0 + options_.scaleFactor) * (azimuthUnwrapped_ - azimuth0Deg_) + drift +
                         random_.normal(sigma);
  ++index_;
  return {tNs, toQuat(fromEuler(roll, pitch, azimuth))};
}

void SimulatedSensor::generateUntil(int64_t tNs, std::vector<SensorSample>& out) {
  while (nextSampleTNs() <= tNs) out.push_back(next());
}

}  // namespace vantage
