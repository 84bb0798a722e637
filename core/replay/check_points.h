// The check points of the registration error, one rule for vantage-track and the tool's
// verification (docs/vantage-track.md, "Check points"): a cols x rows grid across the view
// (checkPointGrid) less the grid points within the template half-size (N / 2 px, both
// axes) of an enabled landmark in view in the true image. Near a landmark in view matching
// pulls the view into register; the paper measures between landmarks.
#pragma once

#include <vector>

#include "core/runtime/drift_corrector.h"
#include "core/runtime/registration_error.h"
#include "core/site/site.h"

namespace vantage {

// The default grid (vantage-track's --check-grid and --check-grid-rows).
constexpr int kCheckCols = 8;
constexpr int kCheckRows = 6;

// One frame's registration error at its check points.
struct FrameErrors {
  std::vector<Vec2> points;  // the check points used (pixels of the true view)
  // Empty points (every grid point excluded): no error measured, both all zero.
  RegistrationError uncorrected, corrected;
};

class CheckPoints {
 public:
  // The site's camera, enabled landmarks and template size N.
  explicit CheckPoints(const Site& site, int cols = kCheckCols, int rows = kCheckRows);

  // The check points of a frame whose true orientation is trueR_VW, in grid order.
  std::vector<Vec2> at(const Mat3& trueR_VW) const;
  // The error at them of the sensor-only orientation and of it with the correction applied.
  FrameErrors measure(const Mat3& trueR_VW, const Mat3& sensorR_VW,
                      const DriftCorrection& correction) const;

  const std::vector<Vec2>& grid() const { return grid_; }

 private:
  PinholeCamera camera_;
  std::vector<Vec2> grid_;
  std::vector<Vec3> landmarkDirectionsC0_;  // of the enabled landmarks
  double halfTemplatePx_ = 0.0;
};

}  // namespace vantage
