#include "core/vision/landmark.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace vantage {

namespace {

// Landmarks closer than this to the vertical have no usable horizontal axis.
constexpr double kMinHorizontalNorm = 0.14;  // sin(8 deg)
// Half range of the window over which a template's uniqueness is judged.
constexpr int kUniquenessHalfRangePx = 16;

// The re-acquisition range is judged at half resolution (a quarter of the work of the full
// one, which would be 9 times the cost of the rest of a capture); shrunk by this step until
// the wide patch fits in the frame.
constexpr int kReacquisitionShrinkStepPx = 10;

// Uniqueness of a landmark's template over +-halfRangePx around its capture point, at half
// resolution; nullopt when not even the search window's range fits in the frame.
std::optional<double> reacquisitionUniqueness(const cv::Mat& frame, const PinholeCamera& camera,
                                              const TangentFrame& tangent, const Mat3& R_VW,
                                              const cv::Mat& tmpl, int halfRangePx,
                                              int minHalfRangePx, MatchScore score) {
  cv::Mat wide;
  for (int r = halfRangePx; r > minHalfRangePx; r -= kReacquisitionShrinkStepPx) {
    const int even = r - r % 2;  // keeps the capture point on a half-resolution placement
    const cv::Size size(tmpl.cols + 2 * even, tmpl.rows + 2 * even);
    if (!sampleLandmarkPatch(frame, camera, tangent, R_VW, size, wide)) continue;
    cv::Mat tmplHalf, wideHalf;
    cv::pyrDown(tmpl, tmplHalf);
    cv::pyrDown(wide, wideHalf);
    return assessTemplate(tmplHalf, wideHalf, score).uniqueness;
  }
  return std::nullopt;
}

}  // namespace

std::optional<TangentFrame> TangentFrame::of(const Vec3& directionC0) {
  const Vec3 d = directionC0.normalized();
  const Vec3 right = d.cross(Vec3::UnitY());
  if (!(right.norm() >= kMinHorizontalNorm)) return std::nullopt;  // also NaN
  TangentFrame f;
  f.d = d;
  f.right = right.normalized();
  f.down = d.cross(f.right);
  return f;
}

double patchFocalPx(const CameraIntrinsics& k) { return 0.5 * (k.fx + k.fy); }

Vec3 tangentDirection(const TangentFrame& frame, double focalPx, const Vec2& offsetPx) {
  return frame.d + (offsetPx.x() / focalPx) * frame.right + (offsetPx.y() / focalPx) * frame.down;
}

PatchGeometry patchGeometry(const PinholeCamera& camera, const TangentFrame& frame,
                            const Mat3& R_VW) {
  PatchGeometry g;
  const double f = patchFocalPx(camera.intrinsics());
  const Projection c = camera.project(R_VW * frame.d);
  if (c.status == ProjectionStatus::kBehindCamera) return g;
  // Central differences over +-1 patch px: the projection is smooth at this scale.
  const Projection pu = camera.project(R_VW * tangentDirection(frame, f, Vec2(1, 0)));
  const Projection mu = camera.project(R_VW * tangentDirection(frame, f, Vec2(-1, 0)));
  const Projection pv = camera.project(R_VW * tangentDirection(frame, f, Vec2(0, 1)));
  const Projection mv = camera.project(R_VW * tangentDirection(frame, f, Vec2(0, -1)));
  for (const Projection* p : {&pu, &mu, &pv, &mv})
    if (p->status == ProjectionStatus::kBehindCamera) return g;
  g.centrePx = c.pixel;
  g.axes.col(0) = 0.5 * (pu.pixel - mu.pixel);
  g.axes.col(1) = 0.5 * (pv.pixel - mv.pixel);
  g.valid = std::isfinite(g.axes.sum()) && std::isfinite(g.centrePx.sum());
  return g;
}

Vec3 landmarkDirection(const PinholeCamera& camera, const Vec2& pixel, const Mat3& R_VW) {
  return (R_VW.transpose() * camera.backProject(pixel)).normalized();
}

bool sampleLandmarkPatch(const cv::Mat& frame, const PinholeCamera& camera,
                         const TangentFrame& tangent, const Mat3& R_VW, cv::Size size,
                         cv::Mat& out) {
  const PatchGeometry g = patchGeometry(camera, tangent, R_VW);
  return g.valid && sampleAffinePatch(frame, g.centrePx, g.axes, size, out);
}

std::optional<Landmark> captureLandmark(const cv::Mat& frame, const PinholeCamera& camera,
                                        const Mat3& R_VW, const Vec3& directionC0,
                                        const CaptureOptions& options, std::string* why) {
  auto fail = [&](const char* reason) -> std::optional<Landmark> {
    if (why) *why = reason;
    return std::nullopt;
  };
  const std::optional<TangentFrame> tangent = TangentFrame::of(directionC0);
  if (!tangent) return fail("the direction is too close to straight up or down");
  const int n = options.templateSizePx;
  Landmark lm;
  lm.directionC0 = tangent->d;
  lm.captureR_VW = R_VW;
  lm.captureRollDeg = toEuler(R_VW).rollDeg;
  if (!sampleLandmarkPatch(frame, camera, *tangent, R_VW, cv::Size(n, n), lm.tmpl))
    return fail("the template does not fit inside the image there");
  // Uniqueness is judged over a window wider than the search window: a look-alike just
  // outside it is reached after a small prediction error, and on soft images the peak's
  // own lobe can be wider than +-n.
  cv::Mat target;
  const cv::Size wide(n + 2 * std::max(2 * options.searchHalfWidthPx, kUniquenessHalfRangePx),
                      n + 2 * std::max(2 * options.searchHalfHeightPx, kUniquenessHalfRangePx));
  if (!sampleLandmarkPatch(frame, camera, *tangent, R_VW, wide, target))
    return fail("the search window does not fit inside the image there");
  lm.quality = assessTemplate(lm.tmpl, target, options.score);
  const int nearHalfRangePx = (wide.width - n) / 2;
  if (options.reacquireHalfRangePx > nearHalfRangePx) {
    if (auto u =
            reacquisitionUniqueness(frame, camera, *tangent, R_VW, lm.tmpl,
                                    options.reacquireHalfRangePx, nearHalfRangePx, options.score)) {
      lm.quality.reacquisitionUniqueness = *u;
      if (*u < weakUniquenessBelow(options.score)) lm.quality.weakUniqueness = true;
    }
  }
  return lm;
}

}  // namespace vantage
