// The azimuth and elevation of a direction in a frame whose y axis is up and whose zero
// azimuth looks down -z (the world, C0; docs/conventions.md): the one definition used by
// the selector, the site file, the tool and the command-line tools.
#pragma once

#include "core/math/rotation.h"

namespace vantage {

// atan2(-x, -z) in degrees, wrapped to (-180, 180]; positive turns left (towards -x).
double directionAzimuthDeg(const Vec3& d);
// asin(y / |d|) in degrees, in [-90, 90]; positive above the horizon.
double directionElevationDeg(const Vec3& d);

}  // namespace vantage
