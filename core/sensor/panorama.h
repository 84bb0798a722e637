// An equirectangular 360 x 180 deg panorama as an 8-bit grey image (and 8-bit colour when
// the file has it), and the mapping between world directions and panorama pixels
// (docs/conventions.md, "Panoramas").
#pragma once

#include <cstddef>
#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/sensor/camera.h"
#include "core/util/image_header.h"

namespace vantage {

// Bad panorama input (missing or unreadable file, not 2:1, empty); the message names the file.
class PanoramaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The largest panorama read: 16384x8192 (134 M pixels; as float colour, 1.6 GB decoded).
inline constexpr int kMaxPanoramaWidthPx = 16384;
// The largest panorama file read, compressed.
inline constexpr size_t kMaxPanoramaFileBytes = size_t{1} << 30;

// The header of a panorama file, read before anything is decoded: a regular file holding a
// JPEG, PNG or OpenEXR image, 2:1, at most kMaxPanoramaWidthPx wide. Throws PanoramaError
// naming the file and what is wrong ("a panorama must be 2:1 (width = 2 x height), got JPEG
// 4000x3000, 8-bit colour").
ImageHeader readPanoramaHeader(const std::string& path);

class Panorama {
 public:
  // Loads JPEG/PNG (8- or 16-bit) or OpenEXR (HDR: tone-mapped so the 99th percentile of
  // luminance maps to white, then sRGB-encoded) and converts to 8-bit grey. A colour file
  // keeps its colour too, 8-bit BGR: each channel scaled as the luminance, sRGB-encoded.
  static Panorama load(const std::string& path);
  // From an image in memory (8U/16U/32F, 1 or 3 channels, BGR); must be 2:1.
  static Panorama fromImage(const cv::Mat& image, const std::string& name = "image");

  const cv::Mat& grey() const { return levels_.front(); }  // CV_8UC1, width = 2 * height
  // CV_8UC3 BGR of grey()'s size when the image had colour (3 or 4 channels), else empty.
  // For 8- and 16-bit images grey() is its cv::COLOR_BGR2GRAY.
  const cv::Mat& colour() const { return colour_; }
  bool hasColour() const { return !colour_.empty(); }
  int width() const { return grey().cols; }
  int height() const { return grey().rows; }
  const std::string& name() const { return name_; }
  double pixelsPerDegree() const { return width() / 360.0; }

  // Level k of an area-averaged pyramid (level 0 = full resolution, each level halves
  // both sides, averaging with wrap-around in azimuth). Built on demand, cached.
  const cv::Mat& level(int k) const;
  int levelCount() const;
  // Level k of the colour pyramid, built the same way (on demand, cached); hasColour() only.
  const cv::Mat& colourLevel(int k) const;

  // World direction (any length, y up) to panorama pixel (u right, v down, pixel centres
  // at integers). Azimuth 0 (looking along -z) is the centre column; positive azimuth
  // (turning left, towards -x) moves left; elevation +90 is row -0.5.
  static Vec2 pixelFromDirection(const Vec3& dirWorld, int width, int height);
  // Inverse of pixelFromDirection: unit world direction of a panorama pixel.
  static Vec3 directionFromPixel(const Vec2& pixel, int width, int height);

 private:
  friend class PanoramaCamera;
  struct Pyramid;  // levels 1.. and padded copies, built once on demand, shared by copies
  // Level k with one wrapped column on each side and one replicated row above and below,
  // so a bilinear sampler needs no border handling. Built on demand, cached.
  const cv::Mat& paddedLevel(int k) const;
  const cv::Mat& paddedColourLevel(int k) const;

  std::string name_;
  cv::Mat colour_;
  mutable std::vector<cv::Mat> levels_;  // just level 0; the rest live in pyramid_
  std::shared_ptr<Pyramid> pyramid_;
};

// Renders the pinhole view of a camera at a given orientation from a panorama: bilinear
// sampling, from a coarser pyramid level where the view is coarser than the panorama.
class PanoramaCamera {
 public:
  // Throws std::invalid_argument for no panorama or intrinsics that fail check().
  PanoramaCamera(std::shared_ptr<const Panorama> panorama, const CameraIntrinsics& intrinsics);

  const CameraIntrinsics& intrinsics() const { return camera_.intrinsics(); }
  const Panorama& panorama() const { return *panorama_; }

  // The view at orientation R_VW (world to camera), 8-bit grey, intrinsics' size. `out` is
  // reallocated only when its size or type differs. Safe to call from several threads.
  void render(const Mat3& R_VW, cv::Mat& out) const;
  cv::Mat render(const Mat3& R_VW) const;
  // The grey view as render() gives it (the same pixels) and the colour view sampled at the
  // same coordinates from the colour pyramid, CV_8UC3 BGR; `colour` is released when the
  // panorama has no colour. One map serves both.
  void renderWithColour(const Mat3& R_VW, cv::Mat& grey, cv::Mat& colour) const;

  // The pyramid level render() samples: floor(log2(footprint)) (0 when < 2, at most the
  // last level), the footprint being the angle a centre pixel spans, 1 / min(fx, fy) rad,
  // in full-resolution panorama pixels. It depends on the intrinsics only.
  int pyramidLevel() const { return level_; }
  // The panorama coordinates render() samples, per output pixel: CV_32FC2 (u, v) in pixels
  // of level pyramidLevel(), u in [-0.5, width - 0.5] (to float rounding), within 0.02 px
  // of the exact map. (remap() then places each sample to 1/32 px.)
  cv::Mat sampleMap(const Mat3& R_VW) const;

 private:
  struct Grid;
  void computeGrid(const Mat3& R_VW, Grid& grid) const;
  void mapBand(const Grid& grid, int cellRow, float offset, cv::Mat& band) const;
  void renderInto(const Mat3& R_VW, cv::Mat& grey, cv::Mat* colour) const;

  std::shared_ptr<const Panorama> panorama_;
  PinholeCamera camera_;
  std::vector<Vec3> rays_;  // camera-frame unit ray per pixel (distortion undone), row-major
  int level_ = 0;
  int gridCols_ = 0, gridRows_ = 0;  // coarse grid: a point every 8 px, past both ends
  std::vector<Vec3> gridRays_;       // camera-frame unit ray per grid point, row-major
};

}  // namespace vantage
