#include "core/math/direction.h"

#include <algorithm>
#include <cmath>

namespace vantage {

double directionAzimuthDeg(const Vec3& d) { return wrapDeg(radToDeg(std::atan2(-d.x(), -d.z()))); }

double directionElevationDeg(const Vec3& d) {
  return radToDeg(std::asin(std::clamp(d.y() / d.norm(), -1.0, 1.0)));
}

}  // namespace vantage
