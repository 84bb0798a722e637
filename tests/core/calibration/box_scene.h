// A synthetic viewing spot whose wireframe model is exact: box buildings around the viewpoint
// on a ground plane under a bright sky, rendered by casting rays (2 x 2 per pixel) so the
// views have the model's edges where the model says, and the model: the box edges that can
// be seen from the viewpoint. For tests of fits to image edges with known answers.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "core/sensor/camera.h"
#include "core/vision/wireframe.h"

namespace vantage::test {

struct Box {
  Vec3 lo, hi;  // world frame (y up), metres
};

class BoxScene {
 public:
  BoxScene() {
    // Buildings 90-280 m away, all round, from below the viewpoint (a roof at y = 0) to
    // 10-45 m above it, some wide, some tall.
    const double azimuths[] = {-170, -135, -100, -75, -50, -20, 10, 40, 75, 110, 140};
    for (size_t i = 0; i < std::size(azimuths); ++i) {
      const double a = degToRad(azimuths[i]);
      const double distance = 90.0 + 19.0 * static_cast<double>((i * 7) % 11);
      const double width = 25.0 + 8.0 * static_cast<double>((i * 3) % 5);
      const double depth = 20.0 + 6.0 * static_cast<double>(i % 4);
      const double height = 10.0 + 7.0 * static_cast<double>((i * 5) % 6);
      // Looking along (-sin a, 0, -cos a) at azimuth a (docs/conventions.md).
      const Vec3 c(-std::sin(a) * distance, 0.0, -std::cos(a) * distance);
      boxes_.push_back({Vec3(c.x() - width / 2, kGroundY, c.z() - depth / 2),
                        Vec3(c.x() + width / 2, height, c.z() + depth / 2)});
    }
  }

  // The grey level seen along a world direction from the viewpoint (the origin).
  double shade(const Vec3& d) const {
    double nearest = 1e30;
    int face = -1;
    for (const Box& b : boxes_) {
      double t0 = 0.0, t1 = 1e30;
      int enter = -1;
      for (int axis = 0; axis < 3; ++axis) {
        if (std::abs(d[axis]) < 1e-12) {
          if (0.0 < b.lo[axis] || 0.0 > b.hi[axis]) t0 = 1e30;
          continue;
        }
        double ta = b.lo[axis] / d[axis], tb = b.hi[axis] / d[axis];
        int side = d[axis] > 0 ? 0 : 1;  // entering through lo (0) or hi (1)
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) t0 = ta, enter = axis * 2 + side;
        t1 = std::min(t1, tb);
      }
      if (t0 < t1 && t0 > 0 && t0 < nearest) nearest = t0, face = enter;
    }
    static constexpr double kFaceGrey[6] = {150, 105, 60, 60, 175, 125};  // -x +x, -y +y, -z +z
    if (face >= 0) return kFaceGrey[face];
    if (d.y() < 0 && kGroundY / d.y() < nearest) return 85.0;
    return 205.0 + 25.0 * d.y();  // sky, brighter upwards
  }

  // The camera's view at R_VW: 2 x 2 rays per pixel averaged, then Gaussian noise of
  // noiseSigma grey levels.
  cv::Mat render(const PinholeCamera& camera, const Mat3& R_VW, double noiseSigma,
                 uint32_t seed) const {
    cv::Mat out(camera.height(), camera.width(), CV_8UC1);
    const Mat3 R_WV = R_VW.transpose();
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, noiseSigma);
    for (int v = 0; v < camera.height(); ++v) {
      for (int u = 0; u < camera.width(); ++u) {
        double sum = 0.0;
        for (double du : {-0.25, 0.25})
          for (double dv : {-0.25, 0.25})
            sum += shade(R_WV * camera.backProject(Vec2(u + du, v + dv)));
        out.at<uint8_t>(v, u) =
            cv::saturate_cast<uint8_t>(sum / 4.0 + (noiseSigma > 0 ? noise(rng) : 0.0));
      }
    }
    return out;
  }

  // The box edges the viewpoint sees (their midpoint not behind another face), as a model.
  Wireframe model() const {
    Wireframe w;
    w.name = "boxes";
    for (const Box& b : boxes_) {
      std::array<Vec3, 8> c;
      for (int k = 0; k < 8; ++k)
        c[k] = Vec3(k & 1 ? b.hi.x() : b.lo.x(), k & 2 ? b.hi.y() : b.lo.y(),
                    k & 4 ? b.hi.z() : b.lo.z());
      for (int a = 0; a < 8; ++a) {
        for (int bit : {1, 2, 4}) {
          if (a & bit) continue;
          const Vec3 p = c[a], q = c[a | bit];
          if (bit != 2 && p.y() < 0) continue;  // the ground's edges: hidden by the roof
          if (visible(0.5 * (p + q))) w.segments.push_back({p, q});
        }
      }
    }
    return w;
  }

  const std::vector<Box>& boxes() const { return boxes_; }

 private:
  static constexpr double kGroundY = -15.0;

  // No face of any box lies between the viewpoint and the point (within a margin).
  bool visible(const Vec3& p) const {
    const double range = p.norm();
    const Vec3 d = p / range;
    for (const Box& b : boxes_) {
      double t0 = 0.0, t1 = 1e30;
      for (int axis = 0; axis < 3; ++axis) {
        if (std::abs(d[axis]) < 1e-12) continue;
        double ta = b.lo[axis] / d[axis], tb = b.hi[axis] / d[axis];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 < t1 && t0 > 0 && t0 < range - 1.0) return false;
    }
    return true;
  }

  std::vector<Box> boxes_;
};

}  // namespace vantage::test
