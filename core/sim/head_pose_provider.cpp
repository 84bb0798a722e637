#include "core/sim/head_pose_provider.h"

#include <algorithm>

namespace vantage {

namespace {
constexpr double kMaxManualPitchDeg = 85.0;  // away from the Euler angles' gimbal lock
}

HeadPose ManualHeadPose::pose() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pose_;
}

void ManualHeadPose::setPose(const HeadPose& pose) {
  std::lock_guard<std::mutex> lock(mutex_);
  pose_ = pose;
  pose_.pitchDeg = std::clamp(pose_.pitchDeg, -kMaxManualPitchDeg, kMaxManualPitchDeg);
}

void ManualHeadPose::turn(double dAzimuthDeg, double dPitchDeg, double dRollDeg) {
  std::lock_guard<std::mutex> lock(mutex_);
  pose_.azimuthUnwrappedDeg += dAzimuthDeg;
  pose_.pitchDeg = std::clamp(pose_.pitchDeg + dPitchDeg, -kMaxManualPitchDeg, kMaxManualPitchDeg);
  pose_.rollDeg += dRollDeg;
}

}  // namespace vantage
