// Pinhole camera with OpenCV's distortion model, in Vantage's camera frame (x right, y up,
// looking down -z) and image frame (u right, v down, origin at the top-left pixel centre).
// See docs/conventions.md.
#pragma once

#include <Eigen/Core>
#include <string>

#include "core/math/rotation.h"

namespace vantage {

using Vec2 = Eigen::Vector2d;

// OpenCV's (k1, k2, p1, p2, k3) radial-tangential model on normalised coordinates.
struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool isZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 0, fy = 0;  // focal lengths in px
  double cx = 0, cy = 0;  // principal point in px
  Distortion distortion;

  // Plausible fields of view of a camera, each axis, in degrees (check() refuses others).
  static constexpr double kMinFovDeg = 1.0;
  static constexpr double kMaxFovDeg = 179.0;

  // Empty when valid, else what is wrong ("fx must be positive and finite, got -3"): also
  // refuses a field of view outside [kMinFovDeg, kMaxFovDeg], a principal point outside the
  // image and distortion that folds the image or scales it more than 5x.
  std::string check() const;

  // Intrinsics for a field of view; vfovDeg <= 0 means square pixels.
  static CameraIntrinsics fromFov(int width, int height, double hfovDeg, double vfovDeg = 0.0);
  // The paper's camera: 640 x 480 px, 51 x 39 deg.
  static CameraIntrinsics paperCamera();

  double hfovDeg() const;  // of the undistorted pinhole
  double vfovDeg() const;
};

enum class ProjectionStatus {
  kInImage,       // in front of the camera and inside the image
  kOutsideImage,  // in front of the camera, outside [-0.5, W-0.5) x [-0.5, H-0.5)
  kBehindCamera,  // z >= 0 in the camera frame: no pixel at all
};

struct Projection {
  ProjectionStatus status = ProjectionStatus::kBehindCamera;
  Vec2 pixel = Vec2::Zero();  // valid unless kBehindCamera
  bool inImage() const { return status == ProjectionStatus::kInImage; }
};

class PinholeCamera {
 public:
  explicit PinholeCamera(const CameraIntrinsics& intrinsics);

  const CameraIntrinsics& intrinsics() const { return k_; }
  int width() const { return k_.width; }
  int height() const { return k_.height; }

  // Camera-frame direction (any length) to pixel.
  Projection project(const Vec3& directionInCamera) const;
  // Pixel to unit direction in the camera frame (z < 0), undoing distortion.
  Vec3 backProject(const Vec2& pixel) const;

  // Normalised image coordinates (y down) <-> pixels, with distortion.
  Vec2 normalizedToPixel(const Vec2& xy) const;
  Vec2 pixelToNormalized(const Vec2& pixel) const;

  bool isInside(const Vec2& pixel, double marginPx = 0.0) const;

 private:
  CameraIntrinsics k_;
};

}  // namespace vantage
