#include "core/runtime/registration_error.h"

#include <algorithm>
#include <cmath>

namespace vantage {

std::vector<Vec2> checkPointGrid(const CameraIntrinsics& camera, int cols, int rows) {
  std::vector<Vec2> points;
  points.reserve(static_cast<size_t>(std::max(cols, 0) * std::max(rows, 0)));
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i)
      points.emplace_back((i + 0.5) * camera.width / cols - 0.5,
                          (j + 0.5) * camera.height / rows - 0.5);
  return points;
}

RegistrationError registrationErrorAt(const PinholeCamera& camera, const Mat3& estimatedR_VW,
                                      const Mat3& trueR_VW,
                                      const std::vector<Vec2>& checkPointsPx) {
  RegistrationError e;
  if (checkPointsPx.empty()) return e;
  const Mat3 delta = estimatedR_VW * trueR_VW.transpose();  // true camera -> estimated camera
  for (const Vec2& px : checkPointsPx) {
    const Vec3 ray = camera.backProject(px);
    const Vec3 drawn = delta * ray;
    const Projection p = camera.project(drawn);
    // A point drawn behind the camera is as wrong as it gets: count half the image width.
    const double errPx =
        p.status == ProjectionStatus::kBehindCamera ? camera.width() / 2.0 : (p.pixel - px).norm();
    const double errDeg = radToDeg(std::atan2(ray.cross(drawn).norm(), ray.dot(drawn)));
    e.meanPx += errPx;
    e.meanDeg += errDeg;
    e.maxPx = std::max(e.maxPx, errPx);
    e.maxDeg = std::max(e.maxDeg, errDeg);
  }
  const double n = static_cast<double>(checkPointsPx.size());
  e.meanPx /= n;
  e.meanDeg /= n;
  return e;
}

RegistrationError registrationError(const PinholeCamera& camera, const Mat3& estimatedR_VW,
                                    const Mat3& trueR_VW, int cols, int rows) {
  return registrationErrorAt(camera, estimatedR_VW, trueR_VW,
                             checkPointGrid(camera.intrinsics(), cols, rows));
}

}  // namespace vantage
