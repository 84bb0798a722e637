// Where the simulated head is at a time: the scripted motion of core/sim/head_motion.h, or a
// head the operator turns by hand in the authoring tool (keyboard or mouse). The simulator
// renders the camera and drives its sensor model from whichever provider it is given.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>

#include "core/sim/head_motion.h"

namespace vantage {

class HeadPoseProvider {
 public:
  virtual ~HeadPoseProvider() = default;
  // The true orientation R_VW of the viewpoint at time t (ns since the start). Called from
  // the simulator's thread; implementations must be safe against concurrent updates.
  virtual Mat3 R_VW(int64_t tNs) const = 0;
};

// The planned motion: a hold at R_VW^0, then turns (HeadMotion, unchanged).
class ScriptedHeadPose : public HeadPoseProvider {
 public:
  explicit ScriptedHeadPose(std::shared_ptr<const HeadMotion> motion)
      : motion_(std::move(motion)) {}
  Mat3 R_VW(int64_t tNs) const override { return motion_->R_VW(tNs); }
  const HeadMotion& motion() const { return *motion_; }

 private:
  std::shared_ptr<const HeadMotion> motion_;
};

// A head turned by the operator: whatever pose was set last, at every time (the sensor
// model sees the same pose the camera renders). Angles as in HeadPose; pitch is kept
// within +-85 deg.
class ManualHeadPose : public HeadPoseProvider {
 public:
  explicit ManualHeadPose(const HeadPose& start = {}) : pose_(start) {}
  Mat3 R_VW(int64_t /*tNs*/) const override { return pose().R_VW(); }

  HeadPose pose() const;
  void setPose(const HeadPose& pose);
  // Adds to the current angles: azimuth positive turns left, pitch positive looks up.
  void turn(double dAzimuthDeg, double dPitchDeg, double dRollDeg = 0.0);

 private:
  mutable std::mutex mutex_;
  HeadPose pose_;
};

}  // namespace vantage
