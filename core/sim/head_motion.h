// Simulated head motion of an operator standing at the viewing spot and looking around
// (docs/simulator.md): a hold at the initial pose R_VW^0 = Ry(initialAzimuthDeg) for the
// calibration (paper 5.2), then head turns at human speeds with smooth (minimum-jerk)
// velocity profiles, pauses, pitch and roll changes and a small fixation jitter. The
// turns go round the full circle one way, then back the other way, so every azimuth is
// seen within about a minute. Angles in degrees, Z-X-Y Euler angles of R_VW.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/math/rotation.h"

namespace vantage {

struct HeadMotionOptions {
  double initialAzimuthDeg = 0.0;  // theta_VW^0 of the calibration pose
  double holdSec = 3.0;            // the calibration hold at the start
  // The operator's error when aligning to R_VW^0: each angle of the held pose is off by a
  // draw uniform in +-alignmentErrorDeg (0: the hold is exactly Ry(initialAzimuthDeg)).
  double alignmentErrorDeg = 0.0;

  double minSpeedDegPerSec = 10.0;  // peak angular speed of a head turn, uniform in [min, max]
  double maxSpeedDegPerSec = 60.0;
  double minTurnDeg = 10.0;  // azimuth change of one turn, uniform in [min, max]
  double maxTurnDeg = 120.0;
  double minPauseSec = 0.3;  // fixation between turns, uniform in [min, max]
  double maxPauseSec = 3.0;
  double maxPitchDeg = 15.0;  // |pitch| stays within this, jitter included
  double maxRollDeg = 3.0;    // |roll| likewise
  double jitterDeg = 0.1;     // fixation jitter amplitude (bound) per axis, 0.3-3 Hz

  // Empty when valid, else what is wrong.
  std::string check() const;
};

// JSON with one key per field (meta.json's simulation.headMotion). from_json updates only
// the keys present; an unknown key or a wrong type throws std::invalid_argument.
void to_json(nlohmann::json& j, const HeadMotionOptions& o);
void from_json(const nlohmann::json& j, HeadMotionOptions& o);

// The head's orientation at a time: R_VW = fromEuler(roll, pitch, azimuth), with the
// azimuth unwrapped (continuous across turns, so it can leave (-180, 180]).
struct HeadPose {
  double rollDeg = 0.0;
  double pitchDeg = 0.0;
  double azimuthUnwrappedDeg = 0.0;
  Mat3 R_VW() const { return fromEuler(rollDeg, pitchDeg, azimuthUnwrappedDeg); }
};

// A planned head motion: a deterministic function of the options, the seed and t. The plan
// is drawn sequentially, so a shorter plan is a prefix of a longer one with the same seed.
class HeadMotion {
 public:
  // Plans durationSec seconds of motion; after that the head keeps its last pose.
  // options.check() must be empty (throws std::invalid_argument otherwise).
  HeadMotion(const HeadMotionOptions& options, uint64_t seed, double durationSec);

  const HeadMotionOptions& options() const { return options_; }
  double durationSec() const { return durationS_; }

  // The pose at time t (ns since the start; before 0 the head holds the initial pose).
  HeadPose pose(int64_t tNs) const;
  Mat3 R_VW(int64_t tNs) const { return pose(tNs).R_VW(); }

 private:
  struct Keyframe {
    double rollDeg, pitchDeg, azimuthDeg;
  };
  struct Turn {  // a minimum-jerk move from one keyframe to the next
    double startSec, durationSec;
    Keyframe from, to;
  };
  struct Jitter {  // three sinusoids per axis
    double amplitudeDeg[3][3];
    double omegaRadPerSec[3][3];
    double phaseRad[3][3];
  };

  HeadMotionOptions options_;
  double durationS_;
  Keyframe hold_{};
  std::vector<Turn> turns_;  // ascending start, not overlapping
  Jitter jitter_{};
};

}  // namespace vantage
