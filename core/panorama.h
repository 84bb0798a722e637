// An equirectangular 360 x 180 deg panorama as an 8-bit grey image, and the mapping
// between world directions and panorama pixels (docs/conventions.md, "Panoramas").
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/camera.h"

namespace vantage {

// Bad panorama input (missing or unreadable file, not 2:1, empty); the message names the file.
class PanoramaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Panorama {
 public:
  // Loads JPEG/PNG (8- or 16-bit) or OpenEXR (HDR: tone-mapped so the 99th percentile of
  // luminance maps to white, then sRGB-encoded) and converts to 8-bit grey.
  static Panorama load(const std::string& path);
  // From an image in memory (8U/16U/32F, 1 or 3 channels, BGR); must be 2:1.
  static Panorama fromImage(const cv::Mat& image, const std::string& name = "image");

  const cv::Mat& grey() const { return levels_.front(); }  // CV_8UC1, width = 2 * height
  int width() const { return grey().cols; }
  int height() const { return grey().rows; }
  const std::string& name() const { return name_; }
  double pixelsPerDegree() const { return width() / 360.0; }

  // Level k of an area-averaged pyramid (level 0 = full resolution, each level halves
  // both sides, averaging with wrap-around in azimuth). Built on demand, cached.
  const cv::Mat& level(int k) const;
  int levelCount() const;

  // World direction (any length, y up) to panorama pixel (u right, v down, pixel centres
  // at integers). Azimuth 0 (looking along -z) is the centre column; positive azimuth
  // (turning left, towards -x) moves left; elevation +90 is row -0.5.
  static Vec2 pixelFromDirection(const Vec3& dirWorld, int width, int height);
  // Inverse of pixelFromDirection: unit world direction of a panorama pixel.
  static Vec3 directionFromPixel(const Vec2& pixel, int width, int height);

 private:
  std::string name_;
  mutable std::vector<cv::Mat> levels_;
};

// Renders the pinhole view of a camera at a given orientation from a panorama: bilinear
// sampling, from a coarser pyramid level where the view is coarser than the panorama.
class PanoramaCamera {
 public:
  PanoramaCamera(std::shared_ptr<const Panorama> panorama, const CameraIntrinsics& intrinsics);

  const CameraIntrinsics& intrinsics() const { return camera_.intrinsics(); }
  const Panorama& panorama() const { return *panorama_; }

  // The view at orientation R_VW (world to camera), 8-bit grey, intrinsics' size. `out` is
  // reallocated only when its size or type differs.
  void render(const Mat3& R_VW, cv::Mat& out) const;
  cv::Mat render(const Mat3& R_VW) const;

 private:
  std::shared_ptr<const Panorama> panorama_;
  PinholeCamera camera_;
  std::vector<Vec3> rays_;  // camera-frame unit ray per pixel (distortion undone), row-major
  // Implementation caches (e.g. coarse map grids) may be added here.
};

}  // namespace vantage
