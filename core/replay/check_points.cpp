#include "core/replay/check_points.h"

#include <cmath>

namespace vantage {

CheckPoints::CheckPoints(const Site& site, int cols, int rows)
    : camera_(site.camera),
      grid_(checkPointGrid(site.camera, cols, rows)),
      halfTemplatePx_(0.5 * site.matcher.templateSizePx) {
  for (const Landmark& lm : site.landmarks)
    if (lm.enabled) landmarkDirectionsC0_.push_back(lm.directionC0);
}

std::vector<Vec2> CheckPoints::at(const Mat3& trueR_VW) const {
  std::vector<Vec2> landmarkPx;
  for (const Vec3& d : landmarkDirectionsC0_) {
    const Projection p = camera_.project(trueR_VW * d);
    if (p.inImage()) landmarkPx.push_back(p.pixel);
  }
  std::vector<Vec2> points;
  points.reserve(grid_.size());
  for (const Vec2& g : grid_) {
    bool nearLandmark = false;
    for (const Vec2& l : landmarkPx)
      nearLandmark |=
          std::abs(g.x() - l.x()) <= halfTemplatePx_ && std::abs(g.y() - l.y()) <= halfTemplatePx_;
    if (!nearLandmark) points.push_back(g);
  }
  return points;
}

FrameErrors CheckPoints::measure(const Mat3& trueR_VW, const Mat3& sensorR_VW,
                                 const DriftCorrection& correction) const {
  FrameErrors e;
  e.points = at(trueR_VW);
  e.uncorrected = registrationErrorAt(camera_, sensorR_VW, trueR_VW, e.points);
  e.corrected = registrationErrorAt(camera_, correction.apply(sensorR_VW), trueR_VW, e.points);
  return e;
}

}  // namespace vantage
