// Registration error as the paper measured it (section 6.3): how far from where they
// really are points of the scene are drawn, at check points that are not landmarks.
#pragma once

#include <vector>

#include "core/sensor/camera.h"

namespace vantage {

struct RegistrationError {
  double meanPx = 0.0, maxPx = 0.0;
  double meanDeg = 0.0, maxDeg = 0.0;
};

// Check points: a cols x rows grid of pixels across the view (inset by half a cell). Each is
// the direction the true orientation sees there, drawn where `estimated` projects it.
RegistrationError registrationError(const PinholeCamera& camera, const Mat3& estimatedR_VW,
                                    const Mat3& trueR_VW, int cols = 5, int rows = 4);

// The check points of registrationError: a cols x rows grid of pixels (inset by half a cell).
std::vector<Vec2> checkPointGrid(const CameraIntrinsics& camera, int cols, int rows);

// The same measure at the given check points (pixels of the true view); all zero when empty.
RegistrationError registrationErrorAt(const PinholeCamera& camera, const Mat3& estimatedR_VW,
                                      const Mat3& trueR_VW, const std::vector<Vec2>& checkPointsPx);

}  // namespace vantage
