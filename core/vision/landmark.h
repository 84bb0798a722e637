// Landmarks (paper 3.2-3.3): distant natural features stored as directions in the initial
// camera frame C0 (W's axes at the viewpoint), each with an N x N template.
//
// Beyond the paper, templates and targets are sampled in the landmark's tangent plane
// rather than the image: patch offset (du, dv) px stands for the direction
// d + (du / f) e_right + (dv / f) e_down in C0, f the camera's focal length. Where that
// lands in the image is, to first order, pixel + A (du, dv) with A the 2x2 local Jacobian
// of the projection. For a landmark at the image centre of an undistorted camera A is the
// rotation by the roll, and eq. (1) follows; elsewhere A also removes the perspective
// stretch (up to 20% at the edge of a 51 deg view) and the lens distortion, so a template
// captured in one part of the view matches in another.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "core/sensor/camera.h"
#include "core/vision/template_matcher.h"

namespace vantage {

struct Landmark {
  int id = 0;
  std::string label;
  Vec3 directionC0 = Vec3(0, 0, -1);  // unit direction in C0
  cv::Mat tmpl;                       // N x N CV_8UC1, in the tangent plane (roll removed)
  double captureRollDeg = 0.0;        // sensor roll when captured
  Mat3 captureR_VW = Mat3::Identity();
  int64_t captureTNs = 0;
  TemplateQuality quality;
  bool enabled = true;
};

// Tangent-plane axes of a direction: e_right (horizontal, to the right when looking along
// d) and e_down (completing the image-like frame). Undefined within ~8 deg of the zenith
// or nadir, where landmarks are refused.
struct TangentFrame {
  Vec3 d, right, down;
  static std::optional<TangentFrame> of(const Vec3& directionC0);
};

// Where a landmark's tangent-plane patch lands in the image at orientation R_VW.
struct PatchGeometry {
  Vec2 centrePx = Vec2::Zero();
  Eigen::Matrix2d axes = Eigen::Matrix2d::Identity();  // image px per patch px, columns u, v
  bool valid = false;                                  // in front of the camera
};

// Focal length used to scale tangent-plane patches: one patch px is about one image px
// at the image centre.
double patchFocalPx(const CameraIntrinsics& k);

PatchGeometry patchGeometry(const PinholeCamera& camera, const TangentFrame& frame,
                            const Mat3& R_VW);

// Paper 3.2: the C0 direction of a picked pixel given the orientation at that moment,
// P_C0 = R_VW^-1 P_C.
Vec3 landmarkDirection(const PinholeCamera& camera, const Vec2& pixel, const Mat3& R_VW);

// The C0 direction of the point at patch offset (du, dv) px from a landmark.
Vec3 tangentDirection(const TangentFrame& frame, double focalPx, const Vec2& offsetPx);

// Samples the (w x h) tangent-plane patch of a landmark from a frame taken at R_VW; false
// when it is behind the camera or does not fit in the image.
bool sampleLandmarkPatch(const cv::Mat& frame, const PinholeCamera& camera,
                         const TangentFrame& tangent, const Mat3& R_VW, cv::Size size,
                         cv::Mat& out);

struct CaptureOptions {
  int templateSizePx = 50;     // N
  int searchHalfWidthPx = 5;   // m, for the uniqueness measure
  int searchHalfHeightPx = 3;  // n
  MatchScore score = MatchScore::kSsd;
  // The runtime's re-acquisition range (CompensatorOptions::reacquireHalfRangePx): a
  // look-alike within it can take a re-acquisition, so uniqueness is judged over it as well
  // (TemplateQuality::reacquisitionUniqueness). 0: not judged.
  int reacquireHalfRangePx = 50;
};

// Paper 3.3: captures a landmark's template from a frame whose orientation R_VW is known
// (right after calibration). Fails (nullopt, with `why`) when the direction is near the
// zenith, behind the camera, or too near the border for the template and search window.
std::optional<Landmark> captureLandmark(const cv::Mat& frame, const PinholeCamera& camera,
                                        const Mat3& R_VW, const Vec3& directionC0,
                                        const CaptureOptions& options, std::string* why = nullptr);

}  // namespace vantage
