// A straight building edge seen from the viewpoint lies on a great circle of the viewing
// sphere. Tracing (vantage-trace's refine and the tool's Trace mode, docs/tracing-models.md)
// snaps a segment clicked roughly along an edge to that edge: edge points are found across
// the segment in an image, a great circle is fitted to them, and the polyline's vertices
// move onto the fitted circles. The image is anything that gives a grey value per world
// direction: the spot's panorama, or a camera frame at a known orientation.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/sensor/camera.h"

namespace vantage {

// Grey values of the scene by world direction (W frame), for the edge fit.
class DirectionSampler {
 public:
  virtual ~DirectionSampler() = default;
  // The grey value (0..255, bilinear, smoothed) seen along the unit direction dW; nullopt
  // where the image does not see it.
  virtual std::optional<double> grey(const Vec3& dW) const = 0;
  // The angle one image pixel spans, radians: the fit's steps, search width and residuals
  // are in these pixels.
  virtual double radPerPx() const = 0;
};

// An equirectangular panorama (docs/conventions.md, "Panoramas"): every direction is seen,
// u wraps and v clamps. radPerPx is 2 pi / width.
class PanoramaSampler : public DirectionSampler {
 public:
  // grey: CV_8UC1, width = 2 x height; smoothed here (Gaussian, sigma 0.6 px).
  explicit PanoramaSampler(const cv::Mat& grey);
  std::optional<double> grey(const Vec3& dW) const override;
  double radPerPx() const override;

 private:
  cv::Mat smoothed_;  // CV_32F
};

// A camera frame at orientation R_VW (P_C = R_VW P_W): a direction is seen where it
// projects inside the image (away from the border pixel, which bilinear sampling needs).
// radPerPx is 1 / fx, the angle of a pixel at the image centre.
class CameraFrameSampler : public DirectionSampler {
 public:
  // frame: CV_8UC1 of the camera's size; smoothed here (Gaussian, sigma 0.6 px).
  CameraFrameSampler(const cv::Mat& frame, const CameraIntrinsics& camera, const Mat3& R_VW);
  std::optional<double> grey(const Vec3& dW) const override;
  double radPerPx() const override;

 private:
  cv::Mat smoothed_;  // CV_32F
  PinholeCamera camera_;
  Mat3 R_VW_;
};

struct GreatCircleFitOptions {
  double searchPx = 3.0;         // how far across the segment to look for its edge, each side
  double minGradient = 4.0;      // grey levels per pixel: weaker is no edge
  double cornerFraction = 0.08;  // each end's share of the segment not sampled (corners
                                 // belong to two edges)
  // Empty when usable, else what is wrong.
  std::string check() const;
};

// The great circle fitted to the edge under the segment from aW to bW (unit directions).
struct GreatCircleFit {
  Vec3 normal = Vec3::Zero();  // unit normal of the circle's plane, on the side of aW x bW
  int inliers = 0;             // edge points on the fitted circle
  int tried = 0;               // points along the segment where the image was looked at
  double rmsPx = 0;            // of the inliers about the circle
  bool ok = false;
  std::string why;  // "" when ok, else why it was not fitted ("no edge under it: ...")
};

GreatCircleFit fitGreatCircleEdge(const DirectionSampler& image, const Vec3& aW, const Vec3& bW,
                                  const GreatCircleFitOptions& options = {});

// The polyline's vertices moved onto the fitted circles of its segments (fits[i] is the
// segment from vertex i to i + 1; fits.size() + 1 == verticesW.size()): a vertex between two
// fitted segments goes where their circles meet (when they differ by 10 deg or more: a
// corner) or midway onto both; a vertex next to one fitted segment goes onto it; the rest
// stay. Unit directions in, unit directions out.
std::vector<Vec3> snapPolyline(const std::vector<Vec3>& verticesW,
                               const std::vector<GreatCircleFit>& fits);

}  // namespace vantage
