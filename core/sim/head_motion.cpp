#include "core/sim/head_motion.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/sim/sim_random.h"

namespace vantage {

namespace {

using DoubleField = std::pair<const char*, double HeadMotionOptions::*>;

const std::vector<DoubleField>& doubleFields() {
  static const std::vector<DoubleField> fields = {
      {"initialAzimuthDeg", &HeadMotionOptions::initialAzimuthDeg},
      {"holdSec", &HeadMotionOptions::holdSec},
      {"alignmentErrorDeg", &HeadMotionOptions::alignmentErrorDeg},
      {"minSpeedDegPerSec", &HeadMotionOptions::minSpeedDegPerSec},
      {"maxSpeedDegPerSec", &HeadMotionOptions::maxSpeedDegPerSec},
      {"minTurnDeg", &HeadMotionOptions::minTurnDeg},
      {"maxTurnDeg", &HeadMotionOptions::maxTurnDeg},
      {"minPauseSec", &HeadMotionOptions::minPauseSec},
      {"maxPauseSec", &HeadMotionOptions::maxPauseSec},
      {"maxPitchDeg", &HeadMotionOptions::maxPitchDeg},
      {"maxRollDeg", &HeadMotionOptions::maxRollDeg},
      {"jitterDeg", &HeadMotionOptions::jitterDeg},
  };
  return fields;
}

// Share of each of the three sinusoids in a bounded sum (the shares add up to 1).
constexpr double kShare[3] = {0.5, 0.3, 0.2};
// Of the moves, this fraction only changes pitch (looking up at a roof, down at the street),
constexpr double kPitchOnlyFraction = 0.15;
// and of the turns, this fraction glances back against the direction of the tour, by half.
constexpr double kBackFraction = 0.2;
// Jitter fades in over this time after the hold, so the pose is continuous.
constexpr double kJitterRampSec = 0.5;

// Minimum-jerk position profile on [0, 1]: zero velocity and acceleration at both ends,
// peak velocity 1.875 at the middle.
double minimumJerk(double tau) { return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau)); }
constexpr double kMinimumJerkPeakVelocity = 1.875;

}  // namespace

std::string HeadMotionOptions::check() const {
  std::ostringstream err;
  auto atLeast0 = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!std::isfinite(initialAzimuthDeg))
    err << "initialAzimuthDeg must be finite, got " << initialAzimuthDeg;
  else if (!atLeast0(holdSec))
    err << "holdSec must be >= 0, got " << holdSec;
  else if (!atLeast0(alignmentErrorDeg) || alignmentErrorDeg > 10)
    err << "alignmentErrorDeg must be in [0, 10], got " << alignmentErrorDeg;
  else if (!std::isfinite(minSpeedDegPerSec) || minSpeedDegPerSec <= 0 ||
           !std::isfinite(maxSpeedDegPerSec) || maxSpeedDegPerSec < minSpeedDegPerSec ||
           maxSpeedDegPerSec > 1000)
    err << "speeds must satisfy 0 < minSpeedDegPerSec <= maxSpeedDegPerSec <= 1000, got "
        << minSpeedDegPerSec << " and " << maxSpeedDegPerSec;
  else if (!std::isfinite(minTurnDeg) || minTurnDeg <= 0 || !std::isfinite(maxTurnDeg) ||
           maxTurnDeg < minTurnDeg || maxTurnDeg > 360)
    err << "turns must satisfy 0 < minTurnDeg <= maxTurnDeg <= 360, got " << minTurnDeg << " and "
        << maxTurnDeg;
  else if (!atLeast0(minPauseSec) || !std::isfinite(maxPauseSec) || maxPauseSec < minPauseSec)
    err << "pauses must satisfy 0 <= minPauseSec <= maxPauseSec, got " << minPauseSec << " and "
        << maxPauseSec;
  else if (!atLeast0(maxPitchDeg) || maxPitchDeg > 80)
    err << "maxPitchDeg must be in [0, 80], got " << maxPitchDeg;
  else if (!atLeast0(maxRollDeg) || maxRollDeg > 45)
    err << "maxRollDeg must be in [0, 45], got " << maxRollDeg;
  else if (!atLeast0(jitterDeg) || jitterDeg > std::min(maxPitchDeg, maxRollDeg))
    err << "jitterDeg must be in [0, min(maxPitchDeg, maxRollDeg)], got " << jitterDeg;
  return err.str();
}

void to_json(nlohmann::json& j, const HeadMotionOptions& o) {
  j = nlohmann::json::object();
  for (const auto& [key, field] : doubleFields()) j[key] = o.*field;
}

void from_json(const nlohmann::json& j, HeadMotionOptions& o) {
  if (!j.is_object()) throw std::invalid_argument("head motion: expected an object");
  const auto& fields = doubleFields();
  for (const auto& [key, value] : j.items()) {
    const auto it = std::find_if(fields.begin(), fields.end(),
                                 [&name = key](const DoubleField& f) { return name == f.first; });
    if (it == fields.end())
      throw std::invalid_argument("head motion: unknown parameter '" + key + "'");
    if (!value.is_number())
      throw std::invalid_argument("head motion: " + key + ": expected a number, got " +
                                  value.dump());
    o.*(it->second) = value.get<double>();
  }
}

HeadMotion::HeadMotion(const HeadMotionOptions& options, uint64_t seed, double durationSec)
    : options_(options), durationS_(durationSec) {
  if (const std::string err = options_.check(); !err.empty())
    throw std::invalid_argument("head motion: " + err);
  if (!std::isfinite(durationS_) || durationS_ < 0)
    throw std::invalid_argument("head motion: duration must be >= 0");

  // Independent streams: the plan, the jitter and the alignment error.
  SimRandom plan(deriveSeed(seed, 0));
  SimRandom jitter(deriveSeed(seed, 1));
  SimRandom align(deriveSeed(seed, 2));

  const double a = options_.alignmentErrorDeg;
  hold_.rollDeg = align.uniform(-a, a);
  hold_.pitchDeg = align.uniform(-a, a);
  hold_.azimuthDeg = options_.initialAzimuthDeg + align.uniform(-a, a);

  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < 3; ++k) {
      jitter_.amplitudeDeg[axis][k] = kShare[k] * options_.jitterDeg;
      jitter_.omegaRadPerSec[axis][k] = 2.0 * kPi * jitter.uniform(0.3, 3.0);
      jitter_.phaseRad[axis][k] = jitter.uniform(0.0, 2.0 * kPi);
    }
  }

  // Keyframe targets stay inside the bounds less the jitter, so the sum stays inside them.
  // A held pose with an alignment error may start outside; the first move brings it in.
  const double pitchLimit = options_.maxPitchDeg - options_.jitterDeg;
  const double rollLimit = options_.maxRollDeg - options_.jitterDeg;
  Keyframe current = hold_;
  int direction = plan.uniform01() < 0.5 ? 1 : -1;
  double tourStartDeg = current.azimuthDeg;
  double t = options_.holdSec;
  while (t < durationS_) {
    Keyframe to = current;
    if (plan.uniform01() < kPitchOnlyFraction) {
      to.pitchDeg = plan.uniform(-pitchLimit, pitchLimit);
    } else {
      const bool back = plan.uniform01() < kBackFraction;
      const double turn = plan.uniform(options_.minTurnDeg, options_.maxTurnDeg);
      to.azimuthDeg += back ? -0.5 * direction * turn : direction * turn;
      to.pitchDeg = plan.uniform(-pitchLimit, pitchLimit);
      to.rollDeg = plan.uniform(-rollLimit, rollLimit);
      // A full circle one way, then round again the other way.
      if ((to.azimuthDeg - tourStartDeg) * direction >= 360.0) {
        direction = -direction;
        tourStartDeg = to.azimuthDeg;
      }
    }
    const double speed = plan.uniform(options_.minSpeedDegPerSec, options_.maxSpeedDegPerSec);
    const double distance = std::sqrt(std::pow(to.azimuthDeg - current.azimuthDeg, 2) +
                                      std::pow(to.pitchDeg - current.pitchDeg, 2) +
                                      std::pow(to.rollDeg - current.rollDeg, 2));
    const double duration = std::max(kMinimumJerkPeakVelocity * distance / speed, 0.2);
    turns_.push_back({t, duration, current, to});
    t += duration + plan.uniform(options_.minPauseSec, options_.maxPauseSec);
    current = to;
  }
}

HeadPose HeadMotion::pose(int64_t tNs) const {
  const double tS = static_cast<double>(tNs) * 1e-9;
  Keyframe k = hold_;
  // The last turn that started at or before t.
  const auto it = std::upper_bound(turns_.begin(), turns_.end(), tS,
                                   [](double t, const Turn& turn) { return t < turn.startSec; });
  if (it != turns_.begin()) {
    const Turn& turn = *std::prev(it);
    const double tau = (tS - turn.startSec) / turn.durationSec;
    if (tau >= 1.0) {
      k = turn.to;
    } else {
      const double s = minimumJerk(tau);
      k.rollDeg = turn.from.rollDeg + s * (turn.to.rollDeg - turn.from.rollDeg);
      k.pitchDeg = turn.from.pitchDeg + s * (turn.to.pitchDeg - turn.from.pitchDeg);
      k.azimuthDeg = turn.from.azimuthDeg + s * (turn.to.azimuthDeg - turn.from.azimuthDeg);
    }
  }

  HeadPose p{k.rollDeg, k.pitchDeg, k.azimuthDeg};
  const double sinceHold = tS - options_.holdSec;
  if (sinceHold > 0 && options_.jitterDeg > 0) {
    const double ramp = minimumJerk(std::min(sinceHold / kJitterRampSec, 1.0));
    double j[3] = {0, 0, 0};
    for (int axis = 0; axis < 3; ++axis)
      for (int i = 0; i < 3; ++i)
        j[axis] += jitter_.amplitudeDeg[axis][i] *
                   std::sin(jitter_.omegaRadPerSec[axis][i] * tS + jitter_.phaseRad[axis][i]);
    p.rollDeg += ramp * j[0];
    p.pitchDeg += ramp * j[1];
    p.azimuthUnwrappedDeg += ramp * j[2];
  }
  return p;
}

}  // namespace vantage
