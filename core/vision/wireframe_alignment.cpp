#include "core/vision/wireframe_alignment.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace vantage {
namespace {

double bilinear(const cv::Mat& img, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  const double fu = u - u0, fv = v - v0;
  auto at = [&](int x, int y) {
    x = std::clamp(x, 0, img.cols - 1);
    y = std::clamp(y, 0, img.rows - 1);
    return static_cast<double>(img.at<float>(y, x));
  };
  return (1 - fv) * ((1 - fu) * at(u0, v0) + fu * at(u0 + 1, v0)) +
         fv * ((1 - fu) * at(u0, v0 + 1) + fu * at(u0 + 1, v0 + 1));
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace

cv::Mat smoothedForAlignment(const cv::Mat& image) {
  cv::Mat smooth;
  image.convertTo(smooth, CV_32F);
  cv::GaussianBlur(smooth, smooth, cv::Size(0, 0), 1.0);
  return smooth;
}

std::vector<EdgeSample> edgeSamples(const Wireframe& wireframe, const PinholeCamera& camera,
                                    const Mat3& R_VW, const Vec3& viewpointW,
                                    const cv::Mat& smoothed, const AlignmentOptions& options) {
  std::vector<EdgeSample> samples;
  // 1 px steps: bilinear samples are linear between pixel centres, so finer steps would only
  // find a pixel's interval; a parabola through three differences gives the sub-pixel offset.
  const double step = 1.0;
  const int n = static_cast<int>(std::ceil(options.searchPx / step));
  std::vector<double> profile(2 * n + 3);
  const Mat3 R_WV = R_VW.transpose();
  for (const Polyline2& line : projectWireframe(wireframe, camera, R_VW, viewpointW, 4.0, 0.0)) {
    const WireframeSegment& seg = wireframe.segments[static_cast<size_t>(line.segmentIndex)];
    const Vec3 a = seg.aW - viewpointW, ab = seg.bW - seg.aW;
    const auto& pts = line.pointsPx;
    std::vector<double> along(pts.size(), 0.0);
    for (size_t i = 1; i < pts.size(); ++i) along[i] = along[i - 1] + (pts[i] - pts[i - 1]).norm();
    const double length = along.back();
    size_t piece = 0;
    for (double s = options.endMarginPx; s <= length - options.endMarginPx;
         s += options.sampleStepPx) {
      while (piece + 2 < pts.size() && along[piece + 1] < s) ++piece;
      const Vec2 d = pts[piece + 1] - pts[piece];
      if (d.norm() < 1e-9) continue;
      EdgeSample e;
      e.segment = line.segmentIndex;
      e.pixelPx = pts[piece] + d * ((s - along[piece]) / d.norm());
      e.normal = Vec2(-d.y() / d.norm(), d.x() / d.norm());
      if (!camera.isInside(e.pixelPx, options.imageMarginPx)) continue;
      e.directionW = (R_WV * camera.backProject(e.pixelPx)).normalized();
      // The segment's point nearest the sample's ray: a + t ab with (a + t ab) x ray = 0.
      const Vec3 c = ab.cross(e.directionW);
      e.alongSegment = c.squaredNorm() > 0
                           ? std::clamp(-a.cross(e.directionW).dot(c) / c.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      // Profile across the segment; the strongest derivative, refined by a parabola.
      for (int k = 0; k < 2 * n + 3; ++k) {
        const Vec2 q = e.pixelPx + e.normal * ((k - n - 1) * step);
        profile[k] = bilinear(smoothed, q.x(), q.y());
      }
      int best = -1;
      double bestGrad = 0;
      auto grad = [&](int k) { return std::abs(profile[k + 1] - profile[k - 1]) / (2 * step); };
      for (int k = 1; k <= 2 * n + 1; ++k) {
        if (grad(k) > bestGrad) bestGrad = grad(k), best = k;
      }
      if (best >= 0 && bestGrad >= options.minGradient) {
        double offset = (best - n - 1) * step;
        if (best > 1 && best < 2 * n + 1) {
          const double gm = grad(best - 1), g0 = grad(best), gp = grad(best + 1);
          const double denom = gm - 2 * g0 + gp;
          if (denom < 0) offset += step * 0.5 * (gm - gp) / denom;
        }
        e.found = true;
        e.offsetPx = offset;
        e.gradient = bestGrad;
      }
      samples.push_back(e);
    }
  }
  return samples;
}

std::vector<double> edgeOffsetsPx(const Wireframe& wireframe, const PinholeCamera& camera,
                                  const Mat3& R_VW, const Vec3& viewpointW, const cv::Mat& image,
                                  const AlignmentOptions& options, int* samplesWithoutEdge) {
  std::vector<double> offsets;
  int noEdge = 0;
  for (const EdgeSample& e :
       edgeSamples(wireframe, camera, R_VW, viewpointW, smoothedForAlignment(image), options)) {
    if (e.found)
      offsets.push_back(std::abs(e.offsetPx));
    else
      ++noEdge;
  }
  if (samplesWithoutEdge) *samplesWithoutEdge = noEdge;
  return offsets;
}

AlignmentStats measureAlignment(const Wireframe& wireframe, const PanoramaCamera& renderer,
                                const std::vector<Mat3>& R_VWs, const Vec3& viewpointW,
                                const AlignmentOptions& options) {
  const PinholeCamera camera(renderer.intrinsics());
  std::vector<double> all;
  AlignmentStats stats;
  cv::Mat view;
  for (const Mat3& R : R_VWs) {
    renderer.render(R, view);
    int noEdge = 0;
    const auto offsets = edgeOffsetsPx(wireframe, camera, R, viewpointW, view, options, &noEdge);
    all.insert(all.end(), offsets.begin(), offsets.end());
    stats.samplesWithoutEdge += noEdge;
  }
  stats.samples = static_cast<int>(all.size());
  stats.medianPx = quantile(all, 0.5);
  stats.p90Px = quantile(all, 0.9);
  const double degPerPx = radToDeg(1.0 / std::min(camera.intrinsics().fx, camera.intrinsics().fy));
  stats.medianDeg = stats.medianPx * degPerPx;
  stats.p90Deg = stats.p90Px * degPerPx;
  return stats;
}

}  // namespace vantage
