#include "core/registration_error.h"

#include <cmath>

namespace vantage {

RegistrationError registrationError(const PinholeCamera& camera, const Mat3& estimatedR_VW,
                                    const Mat3& trueR_VW, int cols, int rows) {
  RegistrationError e;
  const Mat3 delta = estimatedR_VW * trueR_VW.transpose();  // true camera -> estimated camera
  int n = 0;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      const Vec2 px((i + 0.5) * camera.width() / cols - 0.5,
                    (j + 0.5) * camera.height() / rows - 0.5);
      const Vec3 ray = camera.backProject(px);
      const Vec3 drawn = delta * ray;
      const Projection p = camera.project(drawn);
      // A point drawn behind the camera is as wrong as it gets: count half the image width.
      const double errPx = p.status == ProjectionStatus::kBehindCamera ? camera.width() / 2.0
                                                                       : (p.pixel - px).norm();
      const double errDeg = radToDeg(std::atan2(ray.cross(drawn).norm(), ray.dot(drawn)));
      e.meanPx += errPx;
      e.meanDeg += errDeg;
      e.maxPx = std::max(e.maxPx, errPx);
      e.maxDeg = std::max(e.maxDeg, errDeg);
      ++n;
    }
  }
  e.meanPx /= n;
  e.meanDeg /= n;
  return e;
}

}  // namespace vantage
