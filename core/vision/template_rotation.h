// In-plane rotation of a template match (issue 15, item 2): with it one landmark observes roll
// as well as azimuth and pitch.
//
// Inverse compositional Lucas-Kanade (Baker & Matthews, "Lucas-Kanade 20 years on", 2004) on a
// rigid warp of the patch plane: template pixel q (patch px from the template centre, as in
// template_matcher.h) is found at patch position W(q) = R(angle) q + t, with
// R(a) = [cos a, -sin a; sin a, cos a], i.e. at image pixel centre + axes W(q). It starts at
// the integer search's match (t = its offset, angle 0). The template's gradients and Hessian
// are computed once per template (prepareRotationTemplate); each iteration samples the image
// once along the current warp (sampleAffinePatch) and matches the sample's mean and contrast
// to the template's, so a change of exposure does not move the estimate.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/sensor/camera.h"

namespace vantage {

// A template prepared for refineMatchWithRotation: its zero-mean values and steepest-descent
// images (gradient times the warp's Jacobian) over the interior pixels, and the inverse
// Hessian. Invariant: when valid, the vectors hold (width - 2) * (height - 2) values each.
struct RotationTemplate {
  int width = 0, height = 0;
  std::vector<float> values;             // template minus its interior mean, grey levels
  std::vector<float> sdU, sdV, sdAngle;  // d(template)/d(u px, v px, angle rad)
  double contrast = 0.0;                 // RMS of values, grey levels
  Eigen::Matrix3d hessianInverse = Eigen::Matrix3d::Zero();  // of (u px, v px, angle rad)
  Eigen::Vector3d sdSum = Eigen::Vector3d::Zero();           // sums of the steepest-descent images
  Eigen::Vector3d sdValueSum = Eigen::Vector3d::Zero();      // and of them times values
  bool valid = false;  // 8-bit, at least 5 x 5, and textured along both axes and in rotation
};

// Prepares a CV_8UC1 template; anything else (empty, another type, smaller than 5 x 5, flat
// or an edge along one direction) gives valid = false.
RotationTemplate prepareRotationTemplate(const cv::Mat& tmpl);

struct RotationRefineOptions {
  int maxIterations = 10;
  // Converged when a step moves no template pixel by more than this.
  double convergedPx = 0.02;  // the 8-bit samples jitter the fit by about 0.01 px
  // Further than this from the start (the integer search's peak is within 0.5 px of the
  // truth), or rotated beyond maxAngleDeg, the fit went to another peak: not converged.
  double maxShiftPx = 1.5;
  double maxAngleDeg = 5.0;
  // Empty when valid, else what is wrong.
  std::string check() const;
};

enum class RotationMatchStatus {
  kConverged,
  kBadInput,      // the image is empty or not CV_8UC1, the template not valid, NaN inputs
  kOutsideImage,  // the warped patch does not fit inside the image
  kNotConverged,  // no convergence within maxIterations, or beyond maxShiftPx / maxAngleDeg
};

struct RotationMatch {
  RotationMatchStatus status = RotationMatchStatus::kBadInput;
  bool converged() const { return status == RotationMatchStatus::kConverged; }
  // Template centre from the target centre in the patch axes, as MatchResult::offsetPx.
  Vec2 offsetPx = Vec2::Zero();
  // The image content's rotation against the template in the patch axes (from u toward v):
  // template pixel q is found at R(angle) q + offset.
  double angleDeg = 0.0;
  // 1 sigma of angle and of each offset component, from the residual and the Hessian.
  double angleSigmaDeg = 0.0;
  double offsetSigmaPx = 0.0;
  double residualGrey = 0.0;  // RMS of the photometrically matched residual
  int iterations = 0;
};

// Refines a match of tmpl (prepared) around patch offset startOffsetPx of the patch at
// centrePx with axes (image px per patch px, as sampleAffinePatch) in an 8-bit image.
RotationMatch refineMatchWithRotation(const cv::Mat& image, const Vec2& centrePx,
                                      const Eigen::Matrix2d& axes, const RotationTemplate& tmpl,
                                      const Vec2& startOffsetPx,
                                      const RotationRefineOptions& options = {});

}  // namespace vantage
