#include "core/vision/visual_gyro.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <sstream>
#include <stdexcept>

#include "core/vision/landmark.h"

namespace vantage {

std::string VisualGyroOptions::check() const {
  std::ostringstream err;
  if (maxFeatures < 2 || maxFeatures > 10000)
    err << "maxFeatures must be in [2, 10000], got " << maxFeatures;
  else if (minInliers < 2 || minInliers > maxFeatures)
    err << "minInliers must be in [2, maxFeatures], got " << minInliers;
  else if (!(minInlierRatio >= 0 && minInlierRatio <= 1))
    err << "minInlierRatio must be in [0, 1], got " << minInlierRatio;
  else if (!(minFeatureDistancePx > 0) || !(featureQuality > 0 && featureQuality < 1))
    err << "minFeatureDistancePx must be positive and featureQuality in (0, 1)";
  else if (windowPx < 5 || windowPx % 2 == 0 || pyramidLevels < 0 || pyramidLevels > 6)
    err << "windowPx must be odd and at least 5, pyramidLevels in [0, 6]";
  else if (!(inlierPx > 0) || ransacIterations < 1)
    err << "inlierPx and ransacIterations must be positive";
  return err.str();
}

VisualGyro::VisualGyro(const CameraIntrinsics& camera, const VisualGyroOptions& options)
    : camera_(camera), options_(options) {
  if (const std::string e = options_.check(); !e.empty())
    throw std::invalid_argument("VisualGyro: " + e);
}

void VisualGyro::remember(const cv::Mat& image) {
  image.copyTo(previous_);
  previousPoints_.clear();
}

Mat3 VisualGyro::fit(const std::vector<int>& which) const {
  // Kabsch: the rotation R minimising sum |b_current - R b_previous|^2.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int i : which)
    H += previousBearings_[static_cast<size_t>(i)] *
         currentBearings_[static_cast<size_t>(i)].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * D * svd.matrixU().transpose();
}

std::vector<int> VisualGyro::inliersOf(const Mat3& R) const {
  std::vector<int> in;
  for (size_t i = 0; i < currentPx_.size(); ++i) {
    const Projection p = camera_.project(R * previousBearings_[i]);
    if (p.status == ProjectionStatus::kBehindCamera) continue;
    if ((p.pixel - currentPx_[i]).norm() <= options_.inlierPx) in.push_back(static_cast<int>(i));
  }
  return in;
}

std::optional<VisualRotation> VisualGyro::track(const cv::Mat& image) {
  if (image.empty() || image.type() != CV_8UC1 || image.cols != camera_.width() ||
      image.rows != camera_.height()) {
    previous_.release();
    previousPoints_.clear();
    return std::nullopt;
  }
  if (previous_.empty()) {
    remember(image);
    return std::nullopt;
  }
  if (static_cast<int>(previousPoints_.size()) < options_.maxFeatures / 2) {
    // Corners, spread over the view; those still tracked are kept, so only the gaps fill.
    cv::Mat mask(previous_.size(), CV_8UC1, cv::Scalar(255));
    for (const cv::Point2f& p : previousPoints_)
      cv::circle(mask, p, static_cast<int>(options_.minFeatureDistancePx), cv::Scalar(0), -1);
    std::vector<cv::Point2f> found;
    const int wanted = options_.maxFeatures - static_cast<int>(previousPoints_.size());
    cv::goodFeaturesToTrack(previous_, found, wanted, options_.featureQuality,
                            options_.minFeatureDistancePx, mask, 5);
    previousPoints_.insert(previousPoints_.end(), found.begin(), found.end());
  }
  VisualRotation result;
  std::optional<VisualRotation> out;
  previousBearings_.clear();
  currentPx_.clear();
  currentBearings_.clear();
  std::vector<cv::Point2f> kept;
  if (static_cast<int>(previousPoints_.size()) >= options_.minInliers) {
    std::vector<uchar> status;
    std::vector<float> error;
    const cv::Size window(options_.windowPx, options_.windowPx);
    cv::calcOpticalFlowPyrLK(previous_, image, previousPoints_, points_, status, error, window,
                             options_.pyramidLevels);
    for (size_t i = 0; i < points_.size(); ++i) {
      const Vec2 px(points_[i].x, points_[i].y);
      if (!status[i] || !camera_.isInside(px, options_.windowPx / 2.0)) continue;
      previousBearings_.push_back(
          camera_.backProject(Vec2(previousPoints_[i].x, previousPoints_[i].y)));
      currentPx_.push_back(px);
      currentBearings_.push_back(camera_.backProject(px));
    }
    result.tracked = static_cast<int>(currentPx_.size());
  }
  if (result.tracked >= options_.minInliers) {
    // Two-point RANSAC, then the fit on the largest consensus, refined once.
    std::vector<int> best;
    std::uniform_int_distribution<int> pick(0, result.tracked - 1);
    for (int it = 0; it < options_.ransacIterations; ++it) {
      const int a = pick(random_);
      int b = pick(random_);
      if (b == a) b = (a + 1) % result.tracked;
      std::vector<int> in = inliersOf(fit({a, b}));
      if (in.size() > best.size()) best = std::move(in);
      if (static_cast<int>(best.size()) == result.tracked) break;
    }
    if (static_cast<int>(best.size()) >= 2) best = inliersOf(fit(best));
    result.inliers = static_cast<int>(best.size());
    if (result.inliers >= options_.minInliers &&
        result.inliers >= options_.minInlierRatio * result.tracked) {
      result.R_currentPrevious = fit(best);
      double sum2 = 0.0;
      for (int i : best) {
        const Projection p =
            camera_.project(result.R_currentPrevious * previousBearings_[static_cast<size_t>(i)]);
        sum2 += (p.pixel - currentPx_[static_cast<size_t>(i)]).squaredNorm();
        kept.emplace_back(static_cast<float>(currentPx_[static_cast<size_t>(i)].x()),
                          static_cast<float>(currentPx_[static_cast<size_t>(i)].y()));
      }
      result.rmsPx = std::sqrt(sum2 / result.inliers);
      // Each inlier pins the rotation to about its residual over the focal length; the
      // floor keeps a perfect fit from claiming an exact rotation.
      const double perTrackRad = std::max(result.rmsPx, 0.25) / patchFocalPx(camera_.intrinsics());
      result.sigmaDeg = radToDeg(perTrackRad / std::sqrt(result.inliers / 2.0));
      out = result;
    }
  }
  image.copyTo(previous_);
  previousPoints_ = std::move(kept);  // the inliers go on; the next call fills up the rest
  return out;
}

}  // namespace vantage
