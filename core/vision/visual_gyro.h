// A visual gyro: the camera's rotation from one frame to the next from the images alone.
// Corners are tracked by pyramidal Lucas-Kanade, back-projected through the lens model, and
// the rotation taking the previous frame's bearings onto this one's is found by two-point
// RANSAC and a least-squares (Kabsch) fit on the inliers. Rotation only, as for the
// landmarks: the viewing spot is fixed and what the camera sees is far away.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/sensor/camera.h"

namespace vantage {

struct VisualGyroOptions {
  int maxFeatures = 80;              // corners tracked at most
  int minInliers = 12;               // fewer agreeing: no rotation for this frame
  double minInlierRatio = 0.5;       // of the tracked ones
  double minFeatureDistancePx = 24;  // between corners, so that they spread over the view
  double featureQuality = 0.01;      // cv::goodFeaturesToTrack's, of the strongest corner
  int windowPx = 15;                 // Lucas-Kanade window (odd)
  int pyramidLevels = 2;
  double inlierPx = 1.0;  // a track further than this from the rotation is an outlier
  int ransacIterations = 48;

  // Empty when valid, else what is wrong.
  std::string check() const;
};

struct VisualRotation {
  // b_current = R_currentPrevious * b_previous for the unit bearing (camera coordinates) of
  // any distant point; a camera orientation R_VW moves to R_currentPrevious * R_VW.
  Mat3 R_currentPrevious = Mat3::Identity();
  int tracked = 0, inliers = 0;
  double rmsPx = 0.0;     // the inliers' distance from the rotation
  double sigmaDeg = 0.0;  // 1-sigma of each axis of the rotation, from the residuals
};

class VisualGyro {
 public:
  // options.check() must be empty (throws std::invalid_argument otherwise).
  explicit VisualGyro(const CameraIntrinsics& camera, const VisualGyroOptions& options = {});

  // The rotation from the previous image given (track or remember) to this one: nullopt on
  // the first image or when too few tracks agree. image: CV_8UC1 of the camera's size.
  std::optional<VisualRotation> track(const cv::Mat& image);
  // Keeps the image as the previous one without tracking (frames the caller does not need
  // a rotation for); the next track() finds new corners in it.
  void remember(const cv::Mat& image);
  const VisualGyroOptions& options() const { return options_; }

 private:
  Mat3 fit(const std::vector<int>& which) const;
  std::vector<int> inliersOf(const Mat3& R) const;

  PinholeCamera camera_;
  VisualGyroOptions options_;
  cv::Mat previous_;
  std::vector<cv::Point2f> previousPoints_;
  // The current pair, reused between calls.
  std::vector<cv::Point2f> points_;
  std::vector<Vec3> previousBearings_;
  std::vector<Vec2> currentPx_;
  std::vector<Vec3> currentBearings_;  // back-projected once: RANSAC fits them many times
  std::mt19937 random_{1};             // fixed: the same images give the same rotation
};

}  // namespace vantage
